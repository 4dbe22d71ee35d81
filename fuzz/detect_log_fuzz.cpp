// libFuzzer target: the `unstuck detect` log reader and detectors. Any bytes must either give
// one output row per data row with levels in range, or be refused with an InvalidInput naming
// the file or flag; anything else is a bug. The first byte picks the column selection, so that
// the --sensors and --reward paths are fuzzed too.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <string_view>

#include "detect_log.hpp"
#include "unstuck/error.hpp"

namespace {

[[noreturn]] void fail(const char* what, const std::string& detail) {
  std::fprintf(stderr, "%s: %s\n", what, detail.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace unstuck;
  if (size == 0) return 0;
  DetectColumns columns;
  switch (data[0] % 4) {
    case 0: break;                                   // defaults
    case 1: columns.sensors = {"a", "b"}; break;     // named sensors
    case 2: columns.reward = "r"; break;             // a named reward column
    case 3: columns.sensors = {"a"}; columns.reward = "a"; break;  // overlapping choice
  }
  std::istringstream in(std::string(reinterpret_cast<const char*>(data) + 1, size - 1));
  const DetectorParams params;
  std::ostringstream out, notes;
  long long rows = 0;
  try {
    rows = detect_log(in, "fuzz.csv", columns, params, [&]() -> std::ostream& { return out; },
                      notes);
  } catch (const InvalidInput& e) {
    const std::string_view m = e.what();
    if (m.rfind("fuzz.csv", 0) != 0 && m.rfind("--sensors", 0) != 0 && m.rfind("--reward", 0) != 0)
      fail("refusal names neither the file nor a flag", e.what());
    return 0;
  }
  // One header and one row per data row, each "k,stasis,cyclic,gate" with levels in range.
  std::istringstream result(out.str());
  std::string line;
  if (!std::getline(result, line) || line != "step,stasis,cyclic,gate") fail("bad header", line);
  long long k = 0;
  while (std::getline(result, line)) {
    double v[4];
    char tail = 0;
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf%c", &v[0], &v[1], &v[2], &v[3], &tail) != 4)
      fail("malformed output row", line);
    if (v[0] != static_cast<double>(k)) fail("row numbers out of order", line);
    if (!(v[1] >= 0 && v[1] <= 1 && v[2] >= 0 && v[2] <= 1 && v[3] >= 0 &&
          v[3] <= params.gate.w_max))
      fail("level out of range", line);
    ++k;
  }
  if (k != rows) fail("row count", std::to_string(k) + " vs " + std::to_string(rows));
  return 0;
}
