// `unstuck view`: an animated replay of recorded trials as one self-contained HTML page
// (src/render/replay.hpp, docs/viewer.md).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace unstuck::cli {

struct ViewOptions {
  std::string trace;                 ///< a trace CSV of `unstuck run --trace`, or ""
  std::string condition;             ///< --condition NAME, or ""
  std::vector<std::string> compare;  ///< --compare A,B,...: several side by side
  std::uint64_t seed = 1;
  int trial = 0;
  std::string starts;  ///< "" : independent, shared with --compare
  std::string scenario;
  std::vector<std::string> settings;  ///< --set KEY=VALUE
  long long max_steps = 1'000'000;
  std::string out;  ///< FILE.html
  std::string command_line;
  std::vector<std::string> given_flags;  ///< flags given, to refuse those a trace ignores
};
/// A word as a shell reads it back: itself if plain, else single-quoted.
std::string shell_quote(const std::string& word);

/// Records the trials (or reads the trace), writes the page atomically, prints where. Bad input
/// throws InvalidInput before anything is written.
int view(const ViewOptions& options);

}  // namespace unstuck::cli
