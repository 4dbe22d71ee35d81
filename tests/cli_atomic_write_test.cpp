// Atomic writes: output appears whole or not at all. A run killed (SIGKILL, no chance to clean
// up) in the middle of writing a trace or before its results leaves the target path as it was.
#include <gtest/gtest.h>

#include "atomic_file.hpp"
#include "cli_process.hpp"
#include "journal.hpp"
#include "robust_scenarios.hpp"
#include "scenario_toml.hpp"

namespace unstuck {
namespace {

using testing::Child;
using testing::read_text;
using testing::scratch_dir;
using testing::write_text;

// The temporaries AtomicFile writes beside `target`, and their total size.
std::uintmax_t temp_bytes(const std::filesystem::path& target, int* count) {
  std::uintmax_t bytes = 0;
  *count = 0;
  for (const auto& e : std::filesystem::directory_iterator(target.parent_path())) {
    const std::string name = e.path().filename().string();
    if (name.rfind(target.filename().string() + ".tmp.", 0) == 0) {
      ++*count;
      bytes += e.file_size();
    }
  }
  return bytes;
}

// Arguments of a traced run with no step limit to speak of.
std::vector<std::string> long_trace_args(const std::filesystem::path& scenario,
                                         const std::filesystem::path& target) {
  return {"run", "--condition", "random", "--scenario", scenario.string(), "--max-steps",
          "1000000000", "--trace", target.string()};
}

// Waits (at most a minute) until a few hundred kB of trace have gone to the temporary.
void wait_for_trace(const std::filesystem::path& target, int* temps) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (temp_bytes(target, temps) < 300'000 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
}

TEST(CliAtomicWrite, KilledTraceLeavesTheTargetUntouched) {
  const auto dir = scratch_dir("atomic_trace");
  const auto scenario = dir / "walled.toml";
  write_text(scenario, scenario_to_toml(testing::robust_scenario(true)));
  for (bool existed : {true, false}) {
    const auto target = dir / (existed ? "old.csv" : "new.csv");
    if (existed) write_text(target, "step,x\n0,1\n");
    // Kill it once the trace is well under way (a few hundred kB written).
    int temps = 0;
    Child child(long_trace_args(scenario, target), dir / "out", dir / "err");
    wait_for_trace(target, &temps);
    ASSERT_TRUE(child.running()) << child.err();
    ASSERT_EQ(temps, 1);
    child.signal(SIGKILL);
    EXPECT_EQ(child.wait(30), 128 + SIGKILL);
    if (existed) {
      EXPECT_EQ(read_text(target), "step,x\n0,1\n") << "the previous trace must survive whole";
    } else {
      EXPECT_FALSE(std::filesystem::exists(target)) << "no partial trace at the target path";
    }
    EXPECT_GT(temp_bytes(target, &temps), 300'000u) << "the partial data went to the temporary";
  }
}

TEST(CliAtomicWrite, InterruptedTraceLeavesNeitherTargetNorTemporary) {
  const auto dir = scratch_dir("atomic_trace_int");
  const auto scenario = dir / "walled.toml";
  write_text(scenario, scenario_to_toml(testing::robust_scenario(true)));
  const auto target = dir / "trace.csv";
  int temps = 0;
  Child child(long_trace_args(scenario, target), dir / "out", dir / "err");
  wait_for_trace(target, &temps);
  ASSERT_TRUE(child.running()) << child.err();
  const auto signalled = std::chrono::steady_clock::now();
  child.signal(SIGINT);
  EXPECT_EQ(child.wait(30), 130) << child.err();
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - signalled).count(),
            1.0);
  EXPECT_NE(child.err().find("interrupted by SIGINT at step"), std::string::npos) << child.err();
  EXPECT_FALSE(std::filesystem::exists(target));
  temp_bytes(target, &temps);
  EXPECT_EQ(temps, 0) << "the temporary is removed on a clean stop";
}

TEST(CliAtomicWrite, KilledReproduceWritesNoResults) {
  const auto dir = scratch_dir("atomic_reproduce");
  const auto scenario = dir / "walled.toml";
  write_text(scenario, scenario_to_toml(testing::robust_scenario(true)));
  const auto out = dir / "out";
  Child child({"reproduce", "--scenario", scenario.string(), "--trials", "50", "--max-steps",
               "200000", "--conditions", "random", "--threads", "1", "--out", out.string()},
              dir / "o", dir / "e");
  const auto journal = out / kJournalName;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline &&
         !(std::filesystem::exists(journal) && [&] {
           const std::string text = read_text(journal);
           return std::count(text.begin(), text.end(), '\n') >= 2;
         }()))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_TRUE(child.running());
  child.signal(SIGKILL);
  EXPECT_EQ(child.wait(30), 128 + SIGKILL);
  EXPECT_FALSE(std::filesystem::exists(out / "results.json"));
  // What was journaled before the kill is readable and resumable.
  const JournalContents j = read_journal(journal);
  EXPECT_GE(j.finished, 1u);
  EXPECT_EQ(j.header.trials, 50);
}

TEST(AtomicFile, UncommittedFileLeavesNoTrace) {
  const auto dir = scratch_dir("atomic_unit");
  const auto target = dir / "x.json";
  write_text(target, "old");
  {
    AtomicFile f(target);
    f.stream() << "partial";
    int temps = 0;
    temp_bytes(target, &temps);
    EXPECT_EQ(temps, 1);
    EXPECT_EQ(read_text(target), "old");
  }  // destroyed without commit, e.g. by an exception
  int temps = 0;
  temp_bytes(target, &temps);
  EXPECT_EQ(temps, 0);
  EXPECT_EQ(read_text(target), "old");
  write_file_atomically(target, "new");
  EXPECT_EQ(read_text(target), "new");
  EXPECT_THROW(AtomicFile(dir / "no" / "such" / "dir.json"), std::runtime_error);
}

}  // namespace
}  // namespace unstuck
