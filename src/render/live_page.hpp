// The live page (`unstuck view --live`, docs/viewer.md): the forager simulated in the browser by
// the core compiled to WebAssembly (src/wasm/live_api.cpp, embedded: live_module.hpp), with
// controls to pick the trial, change constants, drag barriers and drop patches, each change
// restarting the run. One self-contained HTML file: nothing is fetched.
#pragma once

#include <string>
#include <vector>

namespace unstuck::render {

/// What the page starts with; the page's controls change all of it.
struct LivePage {
  std::string title;
  std::string command;         ///< the command line that wrote the page
  std::string scenario_toml;   ///< the scenario the settings apply to; "" for the built-in one
  std::string scenario_label;  ///< where it came from ("built-in (paper)", or the file)
  std::string scenario_flag;   ///< " --scenario FILE" for the commands the page prints, or ""
  std::vector<std::string> settings;  ///< --set KEY=VALUE, applied before the page's own edits
  std::string condition = "stasis+cyclic";
  std::string seed = "1";  ///< decimal: a 64-bit seed does not fit a JavaScript number
  int trial = 0;
  bool shared = false;  ///< --starts shared
  long long max_steps = 1'000'000;
};

/// The whole page, `module_js` (live_module_js()) inline. Throws std::invalid_argument if the
/// module's text would end the page's script element early.
std::string live_html(const LivePage& page, const char* module_js);

}  // namespace unstuck::render
