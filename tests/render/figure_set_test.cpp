// Which trial stands for a condition, and every figure of an experiment is a valid, non-blank
// SVG and PNG of the same drawing.
#include "figure_set.hpp"

#include <gtest/gtest.h>

#include <set>

#include "atomic_file.hpp"
#include "condition_names.hpp"
#include "figure.hpp"
#include "recorded_figures.hpp"
#include "render_fixtures.hpp"

namespace unstuck::render {
namespace {

using testing::TempDir;

ConditionResult runs(std::vector<std::pair<long long, Failure>> trials) {
  ConditionResult c;
  for (const auto& [steps, failure] : trials) {
    TrialResult t;
    t.steps = steps;
    t.found_all = failure == Failure::none;
    t.failure = failure;
    c.runs.push_back(t);
    c.found_all += t.found_all;
  }
  return c;
}

TEST(TypicalTrial, IsTheMedianOfTheTrialsThatFoundAll) {
  const auto f = Failure::none, cyc = Failure::cycle;
  EXPECT_EQ(typical_trial(runs({{500, f}, {100, f}, {300, f}})), 2);
  // Even count: the lower median; the failed trial is left out.
  EXPECT_EQ(typical_trial(runs({{500, f}, {100, f}, {1000, cyc}, {300, f}, {400, f}})), 3);
  // Ties go to the lowest trial index.
  EXPECT_EQ(typical_trial(runs({{300, f}, {300, f}, {300, f}})), 1);
}

TEST(TypicalTrial, IsTheFirstOfTheCommonestFailureWhenMostFail) {
  const auto f = Failure::none, st = Failure::stasis, cyc = Failure::cycle;
  EXPECT_EQ(typical_trial(runs({{1000, cyc}, {1000, st}, {200, f}, {1000, st}})), 1);
  EXPECT_EQ(typical_trial(runs({{1000, st}, {1000, st}, {1000, st}})), 0);
  EXPECT_EQ(typical_trial(runs({{1000, cyc}, {1000, st}})), 0);  // tie: the class seen first
}

// Three trials of every paper condition in the tiny scenario, some of which fail.
ExperimentConfig three_trials() {
  ExperimentConfig cfg;
  cfg.trials = 3;
  cfg.seed = 11;
  cfg.max_steps = 4000;
  cfg.threads = 1;
  return cfg;
}

TEST(ExperimentFigures, EveryFigureIsAValidNonBlankSvgAndPng) {
  const ForagerModel model(testing::tiny_scenario());
  const ExperimentConfig cfg = three_trials();
  const ExperimentResult result = run_experiment(model, cfg);
  TempDir dir;
  std::set<std::string> ids;
  testing::for_each_recorded_figure(model, result, [&](const FigureSpec& f) {
    ids.insert(f.id);
    EXPECT_FALSE(f.title.empty());
    EXPECT_NE(f.caption.find("seed"), std::string::npos) << f.id << ": " << f.caption;
    const auto svg = dir / (f.id + ".svg"), png = dir / (f.id + ".png");
    write_file_atomically(svg, render_svg(f.draw, f.width, f.height));
    const std::string png_bytes = render_png(f.draw, f.width, f.height, 2.0);
    write_file_atomically(png, png_bytes);
    const auto [w, h] = testing::png_size(png_bytes);
    EXPECT_EQ(w, static_cast<unsigned>(f.width * 2 + 0.5)) << f.id;
    EXPECT_EQ(h, static_cast<unsigned>(f.height * 2 + 0.5)) << f.id;
    testing::expect_valid_figure_files(svg, png);
  });
  const std::set<std::string> expected = {"arena",
                                          "path-reactive",
                                          "path-random",
                                          "path-stasis",
                                          "path-stasis+noise",
                                          "path-stasis+cyclic",
                                          "timeline-stasis+cyclic",
                                          "times"};
  for (const std::string& id : expected) EXPECT_EQ(ids.count(id), 1u) << id;
  for (const std::string& id : ids) {  // the only extras: failed trials of a condition run
    if (expected.count(id)) continue;
    EXPECT_TRUE(id.starts_with("path-") && id.ends_with("-failure")) << id;
    const std::string name = id.substr(5, id.size() - 5 - 8);
    const auto c = parse_condition(name);
    ASSERT_TRUE(c) << id;
    const auto& runs = result.conditions[c->index()];
    EXPECT_GT(runs.found_all, 0) << id;
    EXPECT_LT(runs.found_all, cfg.trials) << id;
  }
}

// The CLI makes each drawn trial's replay page from the run its figure asks for
// (src/cli/figures.cpp), so every figure trial must be asked for, once and in order, with a
// failed trial among them.
TEST(ExperimentFigures, AskForEveryFigureTrialOnceInOrder) {
  const ForagerModel model(testing::tiny_scenario());
  ExperimentResult result = run_experiment(model, three_trials());
  // One condition with a failure beside trials that found all food: a failure figure too.
  ConditionResult& c = result.conditions.front();
  for (TrialResult& t : c.runs) {
    if (t.found_all) continue;
    t.found_all = true;
    t.failure = Failure::none;
    ++c.found_all;
  }
  c.runs.back().found_all = false;
  c.runs.back().failure = Failure::cycle;
  --c.found_all;
  const std::vector<FigureTrial> trials = experiment_figure_trials(result);
  ASSERT_GT(trials.size(), result.conditions.size());
  std::vector<std::size_t> asked;
  int paths = 0;
  for_each_experiment_figure(
      model, result, [&](const FigureSpec& f) { paths += f.id.starts_with("path-"); },
      [&](std::size_t i) {
        asked.push_back(i);
        return testing::recorded_figure_trial(model, result, trials, i);
      });
  std::vector<std::size_t> expected(trials.size());
  for (std::size_t i = 0; i < expected.size(); ++i) expected[i] = i;
  EXPECT_EQ(asked, expected);
  EXPECT_EQ(paths, static_cast<int>(trials.size()));  // one path figure per trial asked for
}

TEST(ExperimentFigures, PathCaptionNamesTheTypicalTrialAndItsSeed) {
  const ForagerModel model(testing::tiny_scenario());
  ExperimentConfig cfg;
  cfg.trials = 3;
  cfg.seed = 4;
  cfg.max_steps = 3000;
  cfg.threads = 1;
  cfg.conditions = {unstuck::testing::condition("stasis+cyclic")};
  const ExperimentResult result = run_experiment(model, cfg);
  const int trial = typical_trial(result.conditions[0]);
  const std::string seed =
      std::to_string(trial_seed(4, unstuck::testing::condition("stasis+cyclic"), trial));
  int paths = 0;
  testing::for_each_recorded_figure(model, result, [&](const FigureSpec& f) {
    if (f.id != "path-stasis+cyclic") return;
    ++paths;
    EXPECT_NE(f.caption.find("trial " + std::to_string(trial)), std::string::npos) << f.caption;
    EXPECT_NE(f.caption.find("trial seed " + seed), std::string::npos) << f.caption;
  });
  EXPECT_EQ(paths, 1);
}

// A trial of a shared-starts run is replayed only with --starts shared: its captions say so, and
// the arena shows the shared start of trial 0.
TEST(ExperimentFigures, SharedStartsAreNamedInThePathCaptions) {
  const ForagerModel model(testing::tiny_scenario());
  for (const Starts starts : {Starts::independent, Starts::shared}) {
    ExperimentConfig cfg;
    cfg.trials = 2;
    cfg.seed = 4;
    cfg.max_steps = 2000;
    cfg.threads = 1;
    cfg.conditions = {unstuck::testing::condition("stasis")};
    cfg.starts = starts;
    const ExperimentResult result = run_experiment(model, cfg);
    int paths = 0;
    testing::for_each_recorded_figure(model, result, [&](const FigureSpec& f) {
      if (f.id == "arena") {
        const std::uint64_t seed = start_seed(4, unstuck::testing::condition("stasis"), 0, starts);
        EXPECT_NE(f.caption.find("start seed " + std::to_string(seed)), std::string::npos)
            << f.caption;
      }
      if (!f.id.starts_with("path-")) return;
      ++paths;
      EXPECT_EQ(f.caption.find("shared starts") != std::string::npos, starts == Starts::shared)
          << f.caption;
    });
    EXPECT_GE(paths, 1);
  }
}

}  // namespace
}  // namespace unstuck::render
