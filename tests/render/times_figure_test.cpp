// The survival curves are Kaplan–Meier estimates with trials cut off at the limit censored.
#include "times_figure.hpp"

#include <gtest/gtest.h>

namespace unstuck::render {
namespace {

std::vector<TrialResult> trials(std::vector<std::pair<long long, bool>> t) {
  std::vector<TrialResult> out;
  for (const auto& [steps, found] : t) {
    TrialResult r;
    r.steps = steps;
    r.found_all = found;
    r.failure = found ? Failure::none : Failure::cycle;
    out.push_back(r);
  }
  return out;
}

TEST(SurvivalCurve, DropsAtEachFindAndMarksTheCensoredAtTheLimit) {
  const SurvivalCurve c =
      survival_curve(trials({{300, true}, {100, true}, {1000, false}, {100, true}}));
  ASSERT_EQ(c.drops.size(), 2u);
  EXPECT_EQ(c.drops[0].step, 100);
  EXPECT_DOUBLE_EQ(c.drops[0].fraction, 0.5);  // two of four at step 100
  EXPECT_EQ(c.drops[1].step, 300);
  EXPECT_DOUBLE_EQ(c.drops[1].fraction, 0.25);
  ASSERT_EQ(c.censored.size(), 1u);
  EXPECT_EQ(c.censored[0].step, 1000);
  EXPECT_DOUBLE_EQ(c.censored[0].fraction, 0.25);
}

TEST(SurvivalCurve, CensoringBeforeAnEventShrinksTheRiskSet) {
  // Kaplan–Meier: after one of four is censored at 50, the find at 100 removes 1 of 3.
  const SurvivalCurve c = survival_curve(trials({{50, false}, {100, true}, {200, true}, {400, false}}));
  ASSERT_EQ(c.drops.size(), 2u);
  EXPECT_DOUBLE_EQ(c.drops[0].fraction, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(c.drops[1].fraction, 1.0 / 3.0);
  ASSERT_EQ(c.censored.size(), 2u);
  EXPECT_DOUBLE_EQ(c.censored[0].fraction, 1.0);
}

TEST(SurvivalCurve, NoneFoundStaysAtOneAndUnfinishedRunsAreLeftOut) {
  const SurvivalCurve c = survival_curve(trials({{1000, false}, {1000, false}, {0, false}}));
  EXPECT_TRUE(c.drops.empty());
  ASSERT_EQ(c.censored.size(), 1u);
  EXPECT_DOUBLE_EQ(c.censored[0].fraction, 1.0);
}

}  // namespace
}  // namespace unstuck::render
