// Recording a trial and reading it back from `unstuck run --trace` give the same path; bad
// traces are rejected with the file and line.
#include "path_record.hpp"

#include <gtest/gtest.h>

#include "atomic_file.hpp"
#include "condition_names.hpp"
#include "figure_set.hpp"
#include "recorded_figures.hpp"
#include "render_fixtures.hpp"
#include "scenario_toml.hpp"
#include "unstuck/error.hpp"
#include "unstuck/experiment.hpp"
#include "unstuck/trial.hpp"

namespace unstuck::render {
namespace {

using testing::TempDir;

// The tiny world with two large patches, so that many trials eat.
Scenario tiny_scenario() {
  Scenario s = testing::tiny_scenario();
  s.arena.patches = {{{10, 10}, 9.0}, {{22, 18}, 9.0}};  // radius 6
  s.arena.start_region = {2, 20, 14, 28};
  return s;
}

TEST(PathRecorder, RecordsTheStartAndEveryStepAndWhenPatchesAreEaten) {
  const ForagerModel model(tiny_scenario());
  // Facing patch 0 from just below it, so it moves straight in and eats whatever the
  // calibration of the network.
  ForagerState state = model.make_state({10, 17.5}, -M_PI / 2, 3);
  const Vec2 start = state.position;
  PathRecorder recorder(model, state);
  std::vector<int> left_seen;
  const TrialResult r = run_trial(model, unstuck::testing::condition("stasis+cyclic"), state, 20000,
                                  [&](const ForagerState& s) {
                                    recorder(s);
                                    left_seen.push_back(s.patches_left);
                                  });
  const PathRecord rec = recorder.take();
  ASSERT_EQ(rec.samples.size(), static_cast<std::size_t>(r.steps) + 1);
  EXPECT_EQ(rec.first_step, 0);
  EXPECT_EQ(rec.last_step(), r.steps);
  EXPECT_FLOAT_EQ(rec.samples.front().x, static_cast<float>(start.x));
  EXPECT_FLOAT_EQ(rec.samples.back().x, static_cast<float>(state.position.x));
  EXPECT_FLOAT_EQ(rec.samples.back().gate, static_cast<float>(state.gate));
  ASSERT_GE(r.patches_eaten, 1) << "the trial must eat for this test to mean anything";
  ASSERT_EQ(rec.eaten.size(), static_cast<std::size_t>(r.patches_eaten));
  for (const EatenEvent& e : rec.eaten) {
    // At the recorded step one patch fewer is left than the step before.
    ASSERT_GE(e.step, 1);
    const int before = e.step >= 2 ? left_seen[e.step - 2] : 2;
    EXPECT_EQ(left_seen[e.step - 1], before - 1) << "step " << e.step;
    EXPECT_TRUE(rec.final_patches[e.patch].eaten);
  }
}

TEST(ReadTrace, ReadsBackWhatRunTraceWrote) {
  TempDir dir;
  const Scenario s = tiny_scenario();
  write_file_atomically(dir / "tiny.toml", scenario_to_toml(s));
  const ForagerModel model(s);
  // The first of trials 0, 1, ... that eats a patch, so that the inferred eating is checked.
  bool checked_eating = false;
  for (int trial = 0; trial < 10 && !checked_eating; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const auto cli = testing::run_cli(
        "run --condition stasis+cyclic --seed 5 --trial " + std::to_string(trial) +
        " --max-steps 20000 --scenario '" + (dir / "tiny.toml").string() + "' --trace '" +
        (dir / "t.csv").string() + "'");
    ASSERT_EQ(cli.status, 0) << cli.output;
    const PathRecord read = read_trace(dir / "t.csv", s);
    // A real trace fits the scenario it was recorded in (walls, barrier, eating).
    EXPECT_NO_THROW(check_trace_fits(read, s, "t.csv", "tiny.toml"));
    const PathRecord live = testing::record_trial(
        model, unstuck::testing::condition("stasis+cyclic"),
        make_trial_state(model, 5, unstuck::testing::condition("stasis+cyclic"), trial,
                         Starts::independent),
        20000);
    ASSERT_EQ(read.samples.size(), live.samples.size());
    for (std::size_t k = 0; k < live.samples.size(); k += 97) {
      EXPECT_FLOAT_EQ(read.samples[k].x, live.samples[k].x) << k;
      EXPECT_FLOAT_EQ(read.samples[k].y, live.samples[k].y) << k;
      EXPECT_FLOAT_EQ(read.samples[k].gate, live.samples[k].gate) << k;
      EXPECT_FLOAT_EQ(read.samples[k].stasis, live.samples[k].stasis) << k;
      EXPECT_FLOAT_EQ(read.samples[k].lsi, live.samples[k].lsi) << k;
      EXPECT_EQ(read.samples[k].patches_left, live.samples[k].patches_left) << k;
    }
    ASSERT_EQ(read.eaten.size(), live.eaten.size());
    for (std::size_t i = 0; i < live.eaten.size(); ++i) {
      EXPECT_EQ(read.eaten[i].step, live.eaten[i].step);
      EXPECT_EQ(read.eaten[i].patch, live.eaten[i].patch);  // inferred: the nearest patch
    }
    checked_eating = !live.eaten.empty();
  }
  EXPECT_TRUE(checked_eating) << "no trial of 10 ate a patch: the test checked no eating";
}

std::string error_of(const std::string& csv) {
  TempDir dir;
  write_file_atomically(dir / "bad.csv", csv);
  try {
    read_trace(dir / "bad.csv", tiny_scenario());
  } catch (const InvalidInput& e) {
    std::string m = e.what();
    const std::string prefix = (dir / "bad.csv").string();
    EXPECT_EQ(m.rfind(prefix, 0), 0u) << "message does not start with the file: " << m;
    return m.substr(std::min(m.size(), prefix.size()));
  }
  ADD_FAILURE() << "no InvalidInput for:\n" << csv;
  return "";
}

const char* kHeader = "step,x,y,heading,stasis,cyclic,gate,patches_left\n";

TEST(ReadTrace, RejectsBadTracesNamingLineAndColumn) {
  EXPECT_EQ(error_of(""), ": empty file (expected the header of `unstuck run --trace`)");
  EXPECT_NE(error_of("step,x,y\n0,1,2\n").find(":1: no column 'gate'"), std::string::npos);
  EXPECT_NE(error_of(std::string(kHeader) + "0,1,2,0,0,0,0,2\n1,1,oops,0,0,0,0,2\n")
                .find(":3: column 'y': expected a finite number, got 'oops'"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kHeader) + "0,1,2,0,0,0,0,2\n2,1,2,0,0,0,0,2\n")
                .find(":3: column 'step': expected 1 (one row per step), got 2"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kHeader) + "0,1,2,0,0,0,0,1\n1,1,2,0,0,0,0,2\n")
                .find(":3: column 'patches_left': expected a whole number from 0 to 1"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kHeader) + "0,1,2,0,0,0,0,7\n").find("from 0 to 2"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kHeader) + "0,1,2,0,0,0\n").find("expected 8 columns"),
            std::string::npos);
  EXPECT_EQ(error_of(kHeader), ": no data rows after the header");
}

TEST(ReadTrace, AssignsEachEatenPatchToTheNearestUneatenOne) {
  TempDir dir;
  write_file_atomically(dir / "t.csv", std::string(kHeader) +
                                           "0,19,12,0,0,0,0,2\n"    // beside patch 1
                                           "1,19,12,0,0,0,0,1\n"    // patch 1 gone
                                           "2,19,12,0,0,0,0,0\n");  // then patch 0
  const PathRecord r = read_trace(dir / "t.csv", tiny_scenario());
  ASSERT_EQ(r.eaten.size(), 2u);
  EXPECT_EQ(r.eaten[0].patch, 1);
  EXPECT_EQ(r.eaten[0].step, 1);
  EXPECT_EQ(r.eaten[1].patch, 0);
  EXPECT_EQ(r.eaten[1].step, 2);
  EXPECT_TRUE(r.final_patches[0].eaten && r.final_patches[1].eaten);
}

// check_trace_fits on a trace in another world: the message says what differs.
std::string misfit(const std::string& rows) {
  TempDir dir;
  write_file_atomically(dir / "t.csv", std::string(kHeader) + rows);
  const PathRecord r = read_trace(dir / "t.csv", tiny_scenario());
  try {
    check_trace_fits(r, tiny_scenario(), "t.csv", "tiny.toml");
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

TEST(CheckTraceFits, SaysWhatDiffersFromTheScenario) {
  const std::string tail =
      ": the trace does not fit the scenario tiny.toml (was it recorded in another? name that "
      "one with --scenario)";
  // Beside patch 0 (distance 6.3, touching at 7), eating it: fits.
  EXPECT_EQ(misfit("0,16,12,0,0,0,0,2\n1,16,12,0,0,0,0,1\n"), "");
  EXPECT_EQ(misfit("0,16,12,0,0,0,0,1\n"),
            "t.csv: step 0: patches_left is 1 at the start, the scenario has 2 food patches" + tail);
  EXPECT_EQ(misfit("0,16,12,0,0,0,0,2\n1,0.5,12,0,0,0,0,2\n"),
            "t.csv: step 1: the body at (0.5, 12) is not inside the arena (40 x 30, body radius "
            "1)" +
                tail);
  EXPECT_EQ(misfit("0,16,29.5,0,0,0,0,2\n"),
            "t.csv: step 0: the body at (16, 29.5) is not inside the arena (40 x 30, body radius "
            "1)" +
                tail);
  EXPECT_EQ(misfit("0,30.5,15,0,0,0,0,2\n"),
            "t.csv: step 0: the body at (30.5, 15) overlaps arena.barriers[0] (0.5 u from it, body "
            "radius 1)" +
                tail);
  // Eating far from every patch: patch 1, the nearer, is 18.38 u from the body, 11.38 short of
  // touching (radii 1 and 6).
  EXPECT_EQ(misfit("0,35,5,0,0,0,0,2\n1,35,5,0,0,0,0,1\n"),
            "t.csv: step 1: patches_left drops, but the body at (35, 5) is 11.3848 u short of "
            "touching the nearest uneaten patch (arena.patches[1])" +
                tail);
}

}  // namespace
}  // namespace unstuck::render
