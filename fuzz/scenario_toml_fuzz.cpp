// libFuzzer target: the scenario loader. Any text must either load or be refused with an
// InvalidInput that names the file; anything else (a crash, another exception, a sanitizer
// report, a hang) is a bug. What loads must write back to TOML that loads as the same scenario.
#include <cstdint>
#include <cstdlib>
#include <cstdio>
#include <string_view>

#include "scenario_toml.hpp"
#include "unstuck/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace unstuck;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  Scenario scenario;
  try {
    scenario = scenario_from_toml(text, "fuzz.toml");
  } catch (const InvalidInput& e) {
    if (std::string_view(e.what()).rfind("fuzz.toml", 0) != 0) {
      std::fprintf(stderr, "refusal does not name the file: %s\n", e.what());
      std::abort();
    }
    return 0;
  }
  const std::string written = scenario_to_toml(scenario);
  try {
    if (!(scenario_from_toml(written, "written.toml") == scenario)) {
      std::fprintf(stderr, "round trip changed the scenario:\n%s\n", written.c_str());
      std::abort();
    }
  } catch (const InvalidInput& e) {
    std::fprintf(stderr, "written scenario does not load: %s\n%s\n", e.what(), written.c_str());
    std::abort();
  }
  return 0;
}
