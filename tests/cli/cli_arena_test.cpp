// Whole-program tests of `unstuck arena --family FAMILY --seed S --write FILE`: every family
// writes an ordinary scenario file that `scenario --check` accepts, that reads back as the
// generated scenario and that `reproduce --scenario` runs, trial for trial as the library runs
// it; the same seed writes the same bytes; an unknown family or a bad seed exits with status 2
// naming the flag, and writes nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_fixture.hpp"
#include "cli_process.hpp"
#include "condition_names.hpp"
#include "scenario_toml.hpp"
#include "unstuck/arena_families.hpp"
#include "unstuck/experiment.hpp"

namespace unstuck {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using testing::CliResult;
using testing::read_text;
using testing::write_text;

class CliArena : public testing::CliDirTest {
 protected:
  CliArena() : CliDirTest("cli_arena_", 120) {}
  // Writes family's arena for seed to NAME and returns its path.
  std::string write(const std::string& family, const std::string& seed, const std::string& name) {
    const CliResult r =
        run({"arena", "--family", family, "--seed", seed, "--write", path(name).string()});
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("wrote arena family " + family), std::string::npos) << r.out;
    return path(name).string();
  }
  // The flag the message names, and nothing left in the directory but the test's own files.
  void expect_refused(const std::vector<std::string>& args, const std::string& flag) {
    const CliResult r = run(args);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find(flag), std::string::npos) << r.err;
    EXPECT_TRUE(fs::is_empty(dir_)) << "something was written";
  }
};

TEST_F(CliArena, EveryFamilyWritesAScenarioThatChecksAndReadsBackAsGenerated) {
  for (ArenaFamily f : kAllArenaFamilies) {
    const std::string name(arena_family_name(f));
    SCOPED_TRACE(name);
    const std::string file = write(name, "7", name + ".toml");
    const CliResult check = run({"scenario", "--check", file});
    EXPECT_EQ(check.status, 0) << check.err;
    EXPECT_NE(check.out.find("valid scenario"), std::string::npos) << check.out;
    EXPECT_EQ(load_scenario(file), generate_arena(f, 7));
    // The first line says how to write it again; the rest is the scenario writer's.
    const std::string text = read_text(file);
    const std::string first = text.substr(0, text.find('\n') + 1);
    EXPECT_EQ(first, "# Written by: unstuck arena --family " + name +
                         (f == ArenaFamily::paper ? "" : " --seed 7") + "\n");
    EXPECT_EQ(text.substr(first.size()), scenario_to_toml(generate_arena(f, 7)));
  }
}

TEST_F(CliArena, TheSameSeedWritesTheSameBytesAndAnotherSeedOthers) {
  for (const char* family : {"box-canyon", "maze", "clutter", "rooms"}) {
    SCOPED_TRACE(family);
    const std::string a = read_text(write(family, "42", "a.toml"));
    const std::string b = read_text(write(family, "42", "b.toml"));
    const std::string c = read_text(write(family, "43", "c.toml"));
    EXPECT_EQ(a, b);
    EXPECT_NE(a.substr(a.find('\n')), c.substr(c.find('\n')));
  }
  // The paper family ignores the seed.
  EXPECT_EQ(read_text(write("paper", "1", "p1.toml")), read_text(write("paper", "2", "p2.toml")));
  // The largest seed is a seed.
  write("maze", "18446744073709551615", "max.toml");
  EXPECT_EQ(load_scenario(path("max.toml")), generate_arena(ArenaFamily::maze, ~0ull));
}

TEST_F(CliArena, ReproduceRunsAGeneratedArenaAsTheLibraryDoes) {
  const std::string file = write("rooms", "3", "rooms.toml");
  const fs::path out = path("out");
  const CliResult r =
      run({"reproduce", "--scenario", file, "--trials", "3", "--seed", "5", "--max-steps", "30000",
           "--conditions", "reactive,stasis+cyclic", "--out", out.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  // The run's scenario is the generated one.
  EXPECT_EQ(load_scenario(out / "scenario.toml"), generate_arena(ArenaFamily::rooms, 3));
  // Trial for trial what run_experiment gives on the generated scenario.
  const json doc = json::parse(read_text(out / "results.json"));
  const ForagerModel model(generate_arena(ArenaFamily::rooms, 3));
  ExperimentConfig config;
  config.trials = 3;
  config.seed = 5;
  config.max_steps = 30000;
  config.conditions = {testing::condition("reactive"), testing::condition("stasis+cyclic")};
  const ExperimentResult expected = run_experiment(model, config);
  ASSERT_EQ(doc["conditions"].size(), 2u);
  for (std::size_t c = 0; c < 2; ++c) {
    for (std::size_t t = 0; t < 3; ++t) {
      const json& got = doc["conditions"][c]["runs"][t];
      const TrialResult& want = expected.conditions[c].runs[t];
      EXPECT_EQ(got["steps"].get<long long>(), want.steps);
      EXPECT_EQ(got["found_all"].get<bool>(), want.found_all);
      EXPECT_EQ(got["patches_eaten"].get<int>(), want.patches_eaten);
    }
  }
  // And `run` draws one of them with the arena.
  const CliResult one =
      run({"run", "--scenario", file, "--condition", "stasis+cyclic", "--seed", "5", "--trial", "1",
           "--max-steps", "30000", "--figure", path("path.svg").string()});
  ASSERT_EQ(one.status, 0) << one.err;
  EXPECT_NE(one.out.find("steps          " + std::to_string(expected.conditions[1].runs[1].steps)),
            std::string::npos)
      << one.out;
  EXPECT_TRUE(fs::exists(path("path.svg")));
}

TEST_F(CliArena, AnUnknownFamilyIsRefusedNamingTheFlag) {
  for (const char* family : {"hexagon", "", "Maze", "box_canyon", "paper "}) {
    SCOPED_TRACE(family);
    expect_refused({"arena", "--family", family, "--seed", "1", "--write", path("x.toml").string()},
                   "--family");
  }
  const CliResult r = run({"arena", "--family", "hexagon", "--write", path("x.toml").string()});
  EXPECT_NE(r.err.find("unknown arena family 'hexagon' (expected one of paper, box-canyon, maze, "
                       "clutter, rooms, sparse, regrowth, decoys)"),
            std::string::npos)
      << r.err;
}

TEST_F(CliArena, ABadSeedIsRefusedNamingTheFlag) {
  for (const char* seed : {"-1", "1.5", "18446744073709551616", "seven", "", "0x10"}) {
    SCOPED_TRACE(seed);
    expect_refused(
        {"arena", "--family", "maze", "--seed", seed, "--write", path("x.toml").string()},
        "--seed");
  }
}

TEST_F(CliArena, MissingFlagsAreRefusedAndAnExistingFileIsLeftAsItWas) {
  expect_refused({"arena", "--seed", "1", "--write", path("x.toml").string()}, "--family");
  expect_refused({"arena", "--family", "maze", "--seed", "1"}, "--write");
  write_text(path("old.toml"), "kept");
  const CliResult r = run({"arena", "--family", "nope", "--write", path("old.toml").string()});
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(read_text(path("old.toml")), "kept");
  const CliResult s =
      run({"arena", "--family", "maze", "--seed", "x", "--write", path("old.toml").string()});
  EXPECT_EQ(s.status, 2);
  EXPECT_EQ(read_text(path("old.toml")), "kept");
}

}  // namespace
}  // namespace unstuck
