// The replay page writer (src/render/replay.hpp): marks found from synthetic samples with known
// moments, the thinning's windows, stride and budget, and the page's data read back bit for bit.
#include "replay.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "replay_page.hpp"
#include "unstuck/experiment.hpp"
#include "unstuck/trial.hpp"

namespace unstuck::render {
namespace {

// Trial 0 of stasis+cyclic (experiment seed 1) run for `steps` steps and recorded for its
// replay; `end` is its last state.
ReplayTrial recorded(const ForagerModel& model, long long steps, ForagerState& end) {
  const Condition c = *parse_condition("stasis+cyclic");
  end = make_trial_state(model, 1, c, 0, Starts::independent);
  ReplayRecorder rec(model, c, end);
  FailureClassifier classifier(model.scenario().classify);
  advance_trial(model, c, end, steps, classifier, rec);
  return rec.take();
}

// n samples from step 0, the body moving along x, 3 patches left, the gate shut.
ReplayTrial straight_trial(long long n) {
  ReplayTrial t;
  t.condition = "stasis+cyclic";
  for (long long k = 0; k < n; ++k) {
    ReplaySample s;
    s.step = k;
    s.x = 10 + 0.001 * static_cast<double>(k);
    s.y = 20;
    s.patches_left = 3;
    t.samples.push_back(s);
  }
  return t;
}

TEST(FindMarks, MealsGateCrossingsAndRungsAtTheirSteps) {
  ReplayTrial t = straight_trial(100);
  const double w_max = 8;
  for (long long k = 10; k < 100; ++k) t.samples[k].patches_left = 2;
  // 5 % of w_max is 0.4: open from 20 to 29, a weak rise below it at 40 that is no opening.
  for (long long k = 20; k < 30; ++k) t.samples[k].gate = 0.5f;
  t.samples[40].gate = 0.39f;
  t.condition = "progress+recovery";
  // progress+recovery's actions: 1 clear, 2 spin, 3 wait, 4 back up.
  for (long long k = 50; k < 55; ++k) t.samples[k].action = 2;
  for (long long k = 55; k < 60; ++k) t.samples[k].action = 3;
  t.marks.push_back({ReplayMark::Kind::verdict, 99, "failure: cycle"});
  find_marks(t, w_max);
  std::vector<std::pair<long long, std::string>> got;
  for (const ReplayMark& m : t.marks) got.emplace_back(m.step, std::string(mark_kind_name(m.kind)));
  const std::vector<std::pair<long long, std::string>> want = {{10, "meal"},      {20, "gate-open"},
                                                               {30, "gate-shut"}, {50, "rung"},
                                                               {55, "rung"},      {99, "verdict"}};
  EXPECT_EQ(got, want);
  EXPECT_EQ(t.marks[3].label, "spin");
  EXPECT_EQ(t.marks[4].label, "wait");
}

TEST(ThinSamples, ShortTrialKeptWhole) {
  const ReplayTrial t = straight_trial(5000);
  const Thinning th = thin_samples(t, 60000);
  EXPECT_EQ(th.stride, 1);
  EXPECT_EQ(th.kept.size(), 5000u);
}

TEST(ThinSamples, LongTrialKeepsWindowsMealsAndAStrideWithinBudget) {
  ReplayTrial t = straight_trial(1'000'001);
  t.marks.push_back({ReplayMark::Kind::gate_open, 500'000, "gate opens"});
  t.marks.push_back({ReplayMark::Kind::verdict, 1'000'000, "failure: cycle"});
  for (long long k = 300'000; k < 300'250; ++k) t.samples[k].taste = 1;
  const std::size_t budget = 60000;
  const Thinning th = thin_samples(t, budget);
  EXPECT_LE(th.kept.size(), budget);
  EXPECT_EQ(th.window, kReplayWindow);
  // The smallest power of two that fits: half of it would not.
  EXPECT_GT(th.stride, 1);
  EXPECT_EQ(th.stride & (th.stride - 1), 0);
  EXPECT_GT(1'000'001 / (th.stride / 2), static_cast<long long>(budget) - 1000);
  const std::set<std::size_t> kept(th.kept.begin(), th.kept.end());
  EXPECT_TRUE(std::is_sorted(th.kept.begin(), th.kept.end()));
  EXPECT_TRUE(kept.count(0) && kept.count(1'000'000));
  for (long long k = 500'000 - kReplayWindow - 1; k <= 500'000 + kReplayWindow; ++k)
    EXPECT_TRUE(kept.count(static_cast<std::size_t>(k))) << "window step " << k;
  for (long long k = 300'000; k < 300'250; ++k)
    EXPECT_TRUE(kept.count(static_cast<std::size_t>(k))) << "meal step " << k;
  for (std::size_t k : th.kept) {
    const bool near_mark = (k + kReplayWindow + 1 >= 500'000 && k <= 500'000 + kReplayWindow) ||
                           k + kReplayWindow + 1 >= 1'000'000;
    const bool meal = k >= 300'000 && k < 300'250;
    if (!near_mark && !meal && k != 0) {
      EXPECT_EQ(k % static_cast<std::size_t>(th.stride), 0u) << k;
    }
  }
}

TEST(ThinSamples, WindowsNarrowWhenTheyAloneExceedTheBudget) {
  ReplayTrial t = straight_trial(200'000);
  for (long long m = 1000; m < 200'000; m += 1000)
    t.marks.push_back({ReplayMark::Kind::rung, m, "spin"});
  // 199 marks × 202 steps is about 40,000: over a budget of 10,000, so the window narrows.
  const Thinning th = thin_samples(t, 10'000);
  EXPECT_LT(th.window, kReplayWindow);
  EXPECT_LE(th.kept.size(), 10'000u);
}

TEST(ReplayHtml, SelfContainedAndItsDataReadsBackBitForBit) {
  const Scenario sc = paper_scenario();
  const ForagerModel model(sc);
  ForagerState state;
  ReplayTrial t = recorded(model, 3000, state);
  t.title = "a </script> title & more";
  find_marks(t, sc.detectors.gate.w_max);
  ASSERT_EQ(t.samples.size(), 3001u);
  EXPECT_EQ(t.samples.back().x, state.position.x);
  EXPECT_EQ(t.samples.back().heading, state.heading);
  ReplayPage page;
  page.title = "test page";
  page.command = "unstuck view --condition stasis+cyclic";
  page.scenario = &sc;
  page.trials.push_back(t);
  page.budget = 1000;  // so that the trial is thinned
  const std::string html = replay_html(page);
  for (const char* external : {"http://", "https://", " src=", "<link", "@import"})
    EXPECT_EQ(html.find(external), std::string::npos) << external;
  const nlohmann::json data = testing::replay_data(html);
  ASSERT_EQ(data["trials"].size(), 1u);
  const nlohmann::json& d = data["trials"][0];
  EXPECT_EQ(d["title"], t.title);
  const std::vector<long long> steps = testing::replay_steps(d);
  const auto x = testing::replay_column<double>(d, "x");
  const auto heading = testing::replay_column<double>(d, "heading");
  const auto left = testing::replay_column<std::uint16_t>(d, "left");
  ASSERT_EQ(steps.size(), x.size());
  ASSERT_LE(steps.size(), 1000u);
  ASSERT_GT(steps.size(), 100u);
  EXPECT_EQ(steps.front(), 0);
  EXPECT_EQ(steps.back(), 3000);
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const ReplaySample& s = t.samples[static_cast<std::size_t>(steps[i])];
    EXPECT_EQ(x[i], s.x) << "step " << steps[i];
    EXPECT_EQ(heading[i], s.heading) << "step " << steps[i];
    EXPECT_EQ(left[i], s.patches_left);
  }
  EXPECT_EQ(d["marks"].size(), t.marks.size());
  EXPECT_EQ(data["scenario"]["patches"].size(), sc.arena.patches.size());
}

TEST(ReplayHtml, DecoysAreMarkedAndRegrowthIsRecordedInHundredths) {
  // A decoy's entry in the page's scenario has a fifth element, 1 (the player draws it as a
  // ring); a patch growing back is recorded in steps of a hundredth of its first size, with
  // its return and its last growth to full, not at every step.
  Scenario sc = paper_scenario();
  sc.food.regrow_rate = 0.05;
  sc.arena.patches.push_back({{60.0, 45.0}, 2.0, true});
  const ForagerModel model(sc);
  ForagerState state;
  const ReplayTrial t = recorded(model, 20000, state);
  ASSERT_GT(t.bites.size(), 10u);
  long long growths = 0;
  std::vector<double> last(sc.arena.patches.size()), last_radius(sc.arena.patches.size());
  for (std::size_t p = 0; p < last.size(); ++p) last[p] = sc.arena.patches[p].size;
  for (std::size_t p = 0; p < last.size(); ++p) last_radius[p] = 1.0;
  for (const auto& b : t.bites) {
    ASSERT_LT(b.patch, 4);  // never the decoy
    const auto p = static_cast<std::size_t>(b.patch);
    const double grown = b.size - last[p];
    if (grown > 0) {
      ++growths;
      // A hundredth of its size 1 or more, or its return, or its last step to full.
      EXPECT_TRUE(grown >= 0.01 || (last_radius[p] == 0 && b.radius > 0) || b.size == 1.0)
          << "step " << b.step << ": grown " << grown;
    }
    last[p] = b.size;
    last_radius[p] = b.radius;
  }
  EXPECT_GT(growths, 0);
  EXPECT_LT(growths, 20000);
  ReplayPage page;
  page.title = "decoys";
  page.command = "unstuck view";
  page.scenario = &sc;
  page.trials.push_back(t);
  const nlohmann::json data = testing::replay_data(replay_html(page));
  const nlohmann::json& patches = data["scenario"]["patches"];
  ASSERT_EQ(patches.size(), 5u);
  for (std::size_t p = 0; p < 4; ++p) EXPECT_EQ(patches[p].size(), 4u);
  ASSERT_EQ(patches[4].size(), 5u);
  EXPECT_EQ(patches[4][4], 1);
}

}  // namespace
}  // namespace unstuck::render
