// The replay page's player: its script and style sheet, inlined into the page by replay_html()
// (the page fetches nothing). The script reads the page's JSON data element "replay-data" and
// exposes what it draws as window.unstuckViewer (docs/viewer.md), which the browser tests read.
#pragma once

namespace unstuck::render {

const char* replay_player_script();
const char* replay_player_style();

}  // namespace unstuck::render
