// `unstuck evaluate` (include/unstuck/evaluation.hpp, src/app/evaluation_json.hpp): the path
// labels on paths whose answer is known, episodes and quantiles, and the command end to end:
// detectors.json's sweeps, bad input, and evaluate.html loaded in headless Chromium.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>

#include "chromium_check.hpp"
#include "evaluation_json.hpp"
#include "render_fixtures.hpp"
#include "report.hpp"

namespace unstuck {
namespace {

using render::testing::read_bytes;
using render::testing::run_cli;
using render::testing::TempDir;

struct Path {
  std::vector<double> x, y, turn;
  std::vector<char> fed;
  void add(double px, double py, double t = 0.0, bool eating = false) {
    x.push_back(px);
    y.push_back(py);
    turn.push_back(t);
    fed.push_back(eating ? 1 : 0);
  }
};

LabelParams small_window() {
  LabelParams p;
  p.window = 100;
  return p;
}

TEST(EvaluateLabels, AStraightRunIsProductiveAndAStopIsStuckFromItsOnset) {
  // 1 u a step for 300 steps, still for 500, on again for 300.
  Path p;
  for (int k = 0; k < 300; ++k) p.add(k, 50);
  for (int k = 0; k < 500; ++k) p.add(300, 50);
  for (int k = 0; k < 300; ++k) p.add(300 + k, 50);
  const std::vector<StepLabel> l = label_path(p.x, p.y, p.turn, p.fed, small_window());
  const std::vector<Episode> e = episodes_of(l);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].kind, StepLabel::stuck);
  // Confined windows start once the path is within 4 u of the stop: pose 296, and cover it up
  // to 4 u past the stop, pose 800 + 4.
  EXPECT_EQ(e[0].onset, 296);
  EXPECT_EQ(e[0].end, 805);
  for (long long k = 0; k < 296; ++k)
    EXPECT_EQ(l[static_cast<std::size_t>(k)], StepLabel::productive);
}

TEST(EvaluateLabels, CirclingIsLoopingUnlessItFeedsAndWanderingIsNot) {
  // A circle of radius 5 u, 20 poses a lap (turning 2π/20 each step), 600 poses: nearly five
  // turns a window.
  Path p;
  const double step = 2 * std::numbers::pi / 20;
  for (int k = 0; k < 600; ++k)
    p.add(50 + 5 * std::cos(step * k), 50 + 5 * std::sin(step * k), k > 0 ? step : 0.0);
  std::vector<StepLabel> l = label_path(p.x, p.y, p.turn, p.fed, small_window());
  for (const StepLabel s : l) EXPECT_EQ(s, StepLabel::looping);
  // Eating every 50 poses makes every window productive.
  for (std::size_t k = 0; k < p.fed.size(); k += 50) p.fed[k] = 1;
  l = label_path(p.x, p.y, p.turn, p.fed, small_window());
  for (const StepLabel s : l) EXPECT_EQ(s, StepLabel::productive);
  // Turning back and forth (net turn 0) in a small box is neither stuck nor looping.
  Path zigzag;
  for (int k = 0; k < 600; ++k)
    zigzag.add(50 + 10 * std::sin(0.1 * k), 50 + 10 * std::cos(0.07 * k), k % 2 ? 0.3 : -0.3);
  l = label_path(zigzag.x, zigzag.y, zigzag.turn, zigzag.fed, small_window());
  for (const StepLabel s : l) EXPECT_EQ(s, StepLabel::productive);
  // A path shorter than one window is not seen confined.
  Path shortp;
  for (int k = 0; k < 50; ++k) shortp.add(1, 1);
  l = label_path(shortp.x, shortp.y, shortp.turn, shortp.fed, small_window());
  for (const StepLabel s : l) EXPECT_EQ(s, StepLabel::productive);
}

TEST(EvaluateLabels, EpisodesAreMaximalRunsOfOneKind) {
  using L = StepLabel;
  const std::vector<StepLabel> l = {L::productive, L::stuck,      L::stuck,
                                    L::looping,    L::productive, L::looping};
  const std::vector<Episode> e = episodes_of(l);
  ASSERT_EQ(e.size(), 3u);
  EXPECT_EQ(e[0].onset, 1);
  EXPECT_EQ(e[0].end, 3);
  EXPECT_EQ(e[1].kind, L::looping);
  EXPECT_EQ(e[1].onset, 3);
  EXPECT_EQ(e[2].onset, 5);
  EXPECT_EQ(e[2].end, 6);
}

TEST(EvaluateLatency, NearestRankQuantilesCountTheUndetected) {
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(latency_quantile({3, 1, 2, 4}, 0.5), 2);
  EXPECT_EQ(latency_quantile({3, 1, 2, 4}, 0.9), 4);
  EXPECT_EQ(latency_quantile({1, inf, inf}, 0.5), inf);
  EXPECT_EQ(latency_quantile({1, 2, 3, 4, 5, 6, 7, 8, 9, inf}, 0.9), 9);
  EXPECT_TRUE(std::isnan(latency_quantile({}, 0.5)));
}

TEST(EvaluateBaselines, Nav2AndMoveBaseResetTheirTimersAsTheirSourcesDo) {
  BaselineParams b;  // radius and distance 4 u
  ProgressTimers t(b);
  EXPECT_EQ(t.observe({10, 10}, 0.0).nav2, 0.0);  // the first pose is both baselines
  // Still: both times grow.
  ProgressTimers::Elapsed e = t.observe({10, 10}, 5.0);
  EXPECT_EQ(e.nav2, 5.0);
  EXPECT_EQ(e.move_base, 5.0);
  // Exactly 4 u away: move_base resets (>=), Nav2 does not (>).
  e = t.observe({14, 10}, 6.0);
  EXPECT_EQ(e.nav2, 6.0);
  EXPECT_EQ(e.move_base, 0.0);
  // Farther than 4 u from Nav2's baseline (10, 10), 1 u from move_base's: Nav2 resets alone.
  e = t.observe({14.5, 10}, 7.5);
  EXPECT_EQ(e.nav2, 0.0);
  EXPECT_EQ(e.move_base, 1.5);
  // Creeping 1 u at a time never resets until 4 u (move_base) or more (Nav2) have gathered.
  for (int k = 1; k <= 3; ++k) {
    e = t.observe({14.5 + k, 10}, 7.5 + k);
    EXPECT_EQ(e.nav2, k) << k;
  }
  e = t.observe({18.5, 10}, 11.5);  // 4 u from Nav2's (14.5, 10), 4.5 from move_base's (14, 10)
  EXPECT_EQ(e.nav2, 4.0);
  EXPECT_EQ(e.move_base, 0.0);
}

nlohmann::json load(const std::filesystem::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

const nlohmann::json& detector(const nlohmann::json& doc, const std::string& name) {
  for (const nlohmann::json& d : doc["detectors"])
    if (d["name"] == name) return d;
  throw std::runtime_error("no detector " + name);
}

TEST(EvaluateCommand, WritesEverySweepAndTheReactiveAgentsStuckEpisodesAreFound) {
  TempDir dir;
  const auto r = run_cli(
      "evaluate --trials 2 --max-steps 4000 --window 500 --threads 2 "
      "--conditions reactive,stasis+cyclic --out '" +
      (dir / "out").string() + "'");
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json doc = load(dir / "out" / "detectors.json");
  EXPECT_EQ(doc["traces"], 4);
  EXPECT_EQ(doc["conditions"], (nlohmann::json{"reactive", "stasis+cyclic"}));
  EXPECT_EQ(doc["labels"]["window_steps"], 500);
  const long long steps = doc["steps"]["productive"].get<long long>() +
                          doc["steps"]["stuck"].get<long long>() +
                          doc["steps"]["looping"].get<long long>();
  EXPECT_GT(steps, 0);
  EXPECT_LE(steps, 4 * 4000);
  // The reactive agent ends pressed against a barrier: stuck.
  ASSERT_GT(doc["episodes"]["stuck"].get<int>(), 0);
  std::vector<std::string> names;
  for (const nlohmann::json& d : doc["detectors"]) {
    names.push_back(d["name"]);
    ASSERT_TRUE(d.contains("at_default")) << d["name"];
    EXPECT_EQ(d["at_default"]["threshold"], d["default_threshold"]);
    // Raising a threshold flags no more: false alarms never rise, misses never fall.
    double fa = 2, miss = -1;
    for (const nlohmann::json& row : d["sweep"]) {
      EXPECT_LE(row["false_alarm_rate"].get<double>(), fa) << d["name"];
      EXPECT_GE(row["miss_rate"].get<double>(), miss) << d["name"];
      fa = row["false_alarm_rate"];
      miss = row["miss_rate"];
      EXPECT_EQ(row["episodes"].get<int>(),
                doc["episodes"]["stuck"].get<int>() + doc["episodes"]["looping"].get<int>());
    }
  }
  EXPECT_EQ(names,
            (std::vector<std::string>{"stasis", "interval-cycle", "recurrence",
                                      "gate-stasis+cyclic", "gate-stasis+recurrence",
                                      "nav2-progress", "move_base-oscillation", "reward-timeout"}));
  // Pinned still, the pose moves less than the radius: Nav2's checker reports every stuck
  // episode, within a minute (its allowance runs from its last baseline, which may come after
  // the onset as the body settles into the box).
  const nlohmann::json& nav2 = detector(doc, "nav2-progress")["at_default"]["stuck"];
  EXPECT_EQ(nav2["undetected"], 0);
  EXPECT_LE(nav2["p90_latency_s"].get<double>(), 60.0);
  // The stasis detector sees the sensors stop changing and catches them too.
  EXPECT_LT(detector(doc, "stasis")["at_default"]["stuck"]["miss_rate"].get<double>(), 1.0);
  const std::string html = read_bytes(dir / "out" / "evaluate.html");
  EXPECT_NE(html.find("<td class=\"name\">nav2-progress</td>"), std::string::npos);
  EXPECT_NE(html.find("data:image/png;base64,iVBOR"), std::string::npos);
  // The figure alone, as embedded.
  EXPECT_NE(html.find(render::base64(read_bytes(dir / "out" / "evaluate.png"))), std::string::npos);
}

TEST(EvaluateCommand, BadInputExitsTwoNamingTheFlagAndWritesNothing) {
  TempDir dir;
  const std::string out = " --out '" + (dir / "out").string() + "'";
  struct Case {
    std::string args, flag;
  };
  for (const Case& c :
       {Case{"--window 1", "--window"}, Case{"--window 600 --max-steps 500", "--max-steps"},
        Case{"--conditions stasis,sideways", "--conditions"},
        Case{"--conditions stasis,stasis", "--conditions"}, Case{"--trials 0", "--trials"}}) {
    const auto r = run_cli("evaluate " + c.args + out);
    EXPECT_EQ(r.status, 2) << c.args << ": " << r.output;
    EXPECT_NE(r.output.find(c.flag), std::string::npos) << c.args << ": " << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir / "out" / "detectors.json")) << c.args;
    EXPECT_FALSE(std::filesystem::exists(dir / "out" / "evaluate.html")) << c.args;
    EXPECT_FALSE(std::filesystem::exists(dir / "out" / "evaluate.png")) << c.args;
  }
}

TEST(EvaluateInChromium, ThePageLoadsWithoutErrorsAndItsFigureDecodes) {
  const std::string binary = testing::chromium_binary();
  if (binary.empty()) {
    if (std::getenv("UNSTUCK_REQUIRE_CHROMIUM"))
      FAIL() << "UNSTUCK_REQUIRE_CHROMIUM is set but no chromium is installed";
    GTEST_SKIP() << "chromium is not installed (scripts/test.sh installs it)";
  }
  TempDir dir;
  const auto r = run_cli(
      "evaluate --trials 1 --max-steps 2000 --window 500 --conditions "
      "reactive --out '" +
      (dir / "out").string() + "'");
  ASSERT_EQ(r.status, 0) << r.output;
  std::string html = read_bytes(dir / "out" / "evaluate.html");
  for (const bool corrupt : {false, true}) {
    std::string page = html;
    page.insert(page.find("<head>") + 6, testing::kChecker);
    if (corrupt) {
      const std::size_t at = page.find("base64,iVBOR");
      ASSERT_NE(at, std::string::npos);
      page.replace(at + 7, 5, "AAAAA");
    }
    const auto file = dir / (corrupt ? "bad.html" : "checked.html");
    {
      std::ofstream o(file);
      o << page;
    }
    const testing::Check c =
        testing::check_page(testing::Chromium{binary}, file, dir / (corrupt ? "p2" : "p1"));
    EXPECT_EQ(c.images, 1);
    EXPECT_EQ(c.broken, corrupt ? 1 : 0);  // the check can fail
    if (corrupt)
      EXPECT_GE(c.errors, 1);
    else
      EXPECT_EQ(c.errors, 0);
  }
}

}  // namespace
}  // namespace unstuck
