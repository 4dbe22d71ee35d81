// The live page's player: its script and style sheet, inlined into the page by live_html() (the
// page fetches nothing). The script runs the WebAssembly module (src/wasm/live_api.cpp) and
// exposes what it does as window.unstuckLive (docs/viewer.md), which the browser tests call.
#pragma once

namespace unstuck::render {

const char* live_player_script();
const char* live_player_style();

}  // namespace unstuck::render
