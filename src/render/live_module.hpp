// The live page's WebAssembly module (src/wasm/live_api.cpp) as the JavaScript Emscripten makes
// of it (the WebAssembly inline, base64): embedded into the CLI when it is built with
// -DUNSTUCK_WASM=ON (a generated source, CMakeLists.txt), else absent.
#pragma once

namespace unstuck::render {

/// The module's JavaScript (it defines createUnstuckLive()), or nullptr in a build without it.
const char* live_module_js();

}  // namespace unstuck::render
