// `unstuck evaluate` (include/unstuck/evaluation.hpp, src/app/evaluation_json.hpp): the outcome
// labels, episodes, their kinds, latencies and the bootstrap on synthetic traces whose answers
// are known, the windowed path labels, the baselines' timers, the observer agents, and the
// command end to end: detectors.json's sweeps and intervals, determinism across threads, bad
// input, and evaluate.html loaded in headless Chromium.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>

#include "unstuck/error.hpp"
#include "unstuck/experiment.hpp"
#include "unstuck/trial.hpp"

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
  // Confined windows start once the path is within 4 u of the stop: pose 296, and cover it up
  // to 4 u past the stop, pose 800 + 4.
  for (std::size_t k = 0; k < l.size(); ++k)
    EXPECT_EQ(l[k], k >= 296 && k < 805 ? StepLabel::stuck : StepLabel::productive) << k;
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

std::vector<char> meals_at(std::size_t n, std::initializer_list<std::size_t> at) {
  std::vector<char> fed(n, 0);
  for (const std::size_t k : at) fed[k] = 1;
  return fed;
}

TEST(EvaluateOutcomes, AStepIsProductiveIfAMealComesWithinTheHorizonAfterIt) {
  // 100 steps, meals at 20 and 60, horizon 10 steps.
  const std::vector<Outcome> l = outcome_labels(meals_at(100, {20, 60}), 10);
  for (std::size_t k = 0; k < 100; ++k) {
    Outcome want;
    if ((k >= 10 && k < 20) || (k >= 50 && k < 60))
      want = Outcome::productive;  // 20 (or 60) is within (k, k + 10]
    else if (k + 10 <= 99)
      want = Outcome::hopeless;  // the whole horizon is on the trace, and no meal in it
    else
      want = Outcome::censored;  // steps 90 .. 99: the trace ends within the horizon
    EXPECT_EQ(l[k], want) << k;
  }
  // A meal at step k itself does not make k productive: only what comes after it counts.
  EXPECT_EQ(l[20], Outcome::hopeless);
  // Eating steadily: every step but the censored tail is productive.
  std::vector<char> always(50, 1);
  const std::vector<Outcome> a = outcome_labels(always, 5);
  for (std::size_t k = 0; k < 49; ++k) EXPECT_EQ(a[k], Outcome::productive) << k;
  EXPECT_EQ(a[49], Outcome::censored);  // no step after the last
  // A longer horizon turns hopeless steps productive and more of the tail censored.
  const std::vector<Outcome> l40 = outcome_labels(meals_at(100, {20, 60}), 40);
  EXPECT_EQ(l40[0], Outcome::productive);
  EXPECT_EQ(l40[59], Outcome::productive);
  EXPECT_EQ(l40[60], Outcome::censored);  // 60 + 40 > 99, and no meal after 60
  EXPECT_EQ(std::count(l40.begin(), l40.end(), Outcome::hopeless), 0);
  // A horizon below one step is refused.
  EXPECT_THROW(outcome_labels(always, 0), InvalidInput);
}

TEST(EvaluateOutcomes, EpisodesAreMaximalHopelessRuns) {
  const std::vector<Outcome> l = outcome_labels(meals_at(100, {20, 60}), 10);
  const std::vector<Episode> e = hopeless_episodes(l);
  ASSERT_EQ(e.size(), 3u);
  EXPECT_EQ(e[0].onset, 0);
  EXPECT_EQ(e[0].end, 10);
  EXPECT_EQ(e[1].onset, 20);  // from the meal on: the next is 40 steps away
  EXPECT_EQ(e[1].end, 50);
  EXPECT_EQ(e[2].onset, 60);
  EXPECT_EQ(e[2].end, 90);  // then censored
}

TEST(EvaluateOutcomes, EpisodeKindsAreTheFailureClassifiers) {
  ClassifyParams c;  // the scenario's: 20,000 steps, 4 u, 90 u and 10 turns, 10 returns
  c.window_steps = 1000;
  Path p;
  // 500 poses driving 1 u a step, then 1,000 still (pinned), then a circle of radius 10 u, 20
  // poses a lap, for 1,500 poses (75 laps), then a straight drive.
  for (int k = 0; k < 500; ++k) p.add(k * 0.1, 50);
  for (int k = 0; k < 1000; ++k) p.add(50, 50);
  const double step = 2 * std::numbers::pi / 20;
  for (int k = 0; k < 1500; ++k) p.add(50 + 10 * std::cos(step * k), 50 + 10 * std::sin(step * k), step);
  for (int k = 0; k < 1000; ++k) p.add(k, 10);
  // The classifier reads the episode's last 1,000 poses.
  EXPECT_EQ(episode_kind(p.x, p.y, p.turn, 0, 1500, c), Failure::stasis);
  EXPECT_EQ(episode_kind(p.x, p.y, p.turn, 0, 3000, c), Failure::cycle);
  EXPECT_EQ(episode_kind(p.x, p.y, p.turn, 3000, 4000, c), Failure::other);
  // A short episode is read whole: the drive up to the stop makes it other.
  EXPECT_EQ(episode_kind(p.x, p.y, p.turn, 0, 900, c), Failure::other);
  // The same as FailureClassifier fed those poses.
  FailureClassifier f(c);
  for (std::size_t k = 500; k < 1500; ++k) f.observe({p.x[k], p.y[k]}, p.turn[k]);
  EXPECT_EQ(f.classify(), Failure::stasis);
}

TEST(EvaluateScores, LatencyIsFromTheOnsetToTheFirstFlagInTheEpisode) {
  std::vector<double> score(100, 0.0);
  score[5] = 2.0;   // in no episode: a false alarm, not a detection
  score[27] = 1.0;  // in the second episode, 7 steps after its onset
  score[70] = 3.0;  // in the third
  const std::vector<Episode> e = {{0, 3}, {20, 50}, {60, 90}};
  const std::vector<double> l = episode_latencies(score, e, 0.5, 0.1);
  ASSERT_EQ(l.size(), 3u);
  EXPECT_TRUE(std::isinf(l[0]));
  EXPECT_DOUBLE_EQ(l[1], 0.7);
  EXPECT_DOUBLE_EQ(l[2], 1.0);
  // Flagged where score > threshold: at 1.0 the second episode's 1.0 is not past it.
  const std::vector<double> high = episode_latencies(score, e, 1.0, 0.1);
  EXPECT_TRUE(std::isinf(high[1]));
  EXPECT_DOUBLE_EQ(high[2], 1.0);
}

// n traces of one kind: each 1,000 productive steps, flagged 100 + 10 j (j = i mod 5), and two
// episodes, one detected after 1 + j s and one never.
std::vector<TraceScore> synthetic_traces(int n) {
  std::vector<TraceScore> out;
  for (int i = 0; i < n; ++i) {
    const int j = i % 5;
    TraceScore t;
    t.productive = 1000;
    t.flagged_productive = 100 + 10 * j;
    t.latency = {1.0 + j, std::numeric_limits<double>::infinity()};
    out.push_back(t);
  }
  return out;
}

std::vector<const TraceScore*> pointers(const std::vector<TraceScore>& t) {
  std::vector<const TraceScore*> p;
  for (const TraceScore& s : t) p.push_back(&s);
  return p;
}

TEST(EvaluateBootstrap, ResamplesAreSeededAndDrawEveryTraceEquallyOften) {
  const auto a = bootstrap_weights(50, 200, 7), b = bootstrap_weights(50, 200, 7);
  EXPECT_EQ(a, b);  // the same seed, the same resamples
  EXPECT_NE(a, bootstrap_weights(50, 200, 8));
  ASSERT_EQ(a.size(), 200u);
  long long total = 0;
  std::vector<long long> per(50, 0);
  for (const std::vector<int>& w : a) {
    long long sum = 0;
    for (std::size_t t = 0; t < w.size(); ++t) {
      sum += w[t];
      per[t] += w[t];
    }
    EXPECT_EQ(sum, 50);  // each resample draws n traces
    total += sum;
  }
  // Each trace is drawn about 200 times over the 200 resamples (binomial sd 14).
  for (const long long c : per) {
    EXPECT_GT(c, 130);
    EXPECT_LT(c, 270);
  }
  EXPECT_EQ(total, 50 * 200);
  // Fewer resamples are a prefix: resample b depends on b alone, not on how many are drawn.
  const auto few = bootstrap_weights(50, 20, 7);
  for (std::size_t k = 0; k < few.size(); ++k) EXPECT_EQ(few[k], a[k]);
}

TEST(EvaluateBootstrap, PooledRatesAndQuantilesWithIntervalsAroundThem) {
  const std::vector<TraceScore> t = synthetic_traces(40);
  const PooledScore p = pool_scores(pointers(t), bootstrap_weights(40, 500, 1));
  EXPECT_EQ(p.episodes, 80);
  EXPECT_EQ(p.undetected, 40);
  EXPECT_EQ(p.productive, 40000);
  EXPECT_EQ(p.flagged_productive, 8 * (100 + 110 + 120 + 130 + 140));
  EXPECT_DOUBLE_EQ(p.false_alarm_rate.value, 0.12);
  EXPECT_DOUBLE_EQ(p.miss_rate.value, 0.5);
  // Latencies: 8 each of 1 .. 5 s, then 40 undetected. Median: rank 40, the last 5 s.
  EXPECT_DOUBLE_EQ(p.median_latency.value, 5.0);
  EXPECT_TRUE(std::isinf(p.p90_latency.value));
  for (const Estimate& e : {p.false_alarm_rate, p.miss_rate, p.median_latency}) {
    EXPECT_LE(e.low, e.value);
    EXPECT_GE(e.high, e.value);
  }
  EXPECT_LT(p.false_alarm_rate.low, 0.12);  // the traces differ: an interval of some width
  EXPECT_GT(p.false_alarm_rate.high, 0.12);
  // Every trace has one of each episode: the miss rate is 1/2 in every resample.
  EXPECT_DOUBLE_EQ(p.miss_rate.low, 0.5);
  EXPECT_DOUBLE_EQ(p.miss_rate.high, 0.5);
  // No resamples: each interval is its estimate.
  const PooledScore none = pool_scores(pointers(t), {});
  EXPECT_EQ(none.false_alarm_rate.low, none.false_alarm_rate.value);
  EXPECT_EQ(none.false_alarm_rate.high, none.false_alarm_rate.value);
}

TEST(EvaluateBootstrap, IntervalsNarrowWithMoreTraces) {
  double last = 1.0;
  for (const int n : {10, 40, 160, 640}) {
    const std::vector<TraceScore> t = synthetic_traces(n);
    const PooledScore p = pool_scores(pointers(t), bootstrap_weights(t.size(), 400, 3));
    const double width = p.false_alarm_rate.high - p.false_alarm_rate.low;
    EXPECT_LT(width, last) << n;
    EXPECT_GT(width, 0.0) << n;
    last = width;
  }
  // Four times the traces: about half the width (sqrt n); here under 0.3 of n = 10's at 640.
  EXPECT_LT(last, 0.01);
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
  BaselineParams b;  // radius and distance 0.5 m: 5 u (scale.hpp)
  EXPECT_EQ(b.nav2_radius, 5.0);
  EXPECT_EQ(b.move_base_distance, metres(0.5));
  ProgressTimers t(b);
  EXPECT_EQ(t.observe({10, 10}, 0.0).nav2, 0.0);  // the first pose is both baselines
  // Still: both times grow.
  ProgressTimers::Elapsed e = t.observe({10, 10}, 5.0);
  EXPECT_EQ(e.nav2, 5.0);
  EXPECT_EQ(e.move_base, 5.0);
  // Exactly 5 u away: move_base resets (>=), Nav2 does not (>).
  e = t.observe({15, 10}, 6.0);
  EXPECT_EQ(e.nav2, 6.0);
  EXPECT_EQ(e.move_base, 0.0);
  // Farther than 5 u from Nav2's baseline (10, 10), 0.5 u from move_base's: Nav2 resets alone.
  e = t.observe({15.5, 10}, 7.5);
  EXPECT_EQ(e.nav2, 0.0);
  EXPECT_EQ(e.move_base, 1.5);
  // Creeping 1 u at a time never resets until 5 u (move_base) or more (Nav2) have gathered.
  for (int k = 1; k <= 4; ++k) {
    e = t.observe({15.5 + k, 10}, 7.5 + k);
    EXPECT_EQ(e.nav2, k) << k;
  }
  e = t.observe({20.5, 10}, 12.5);  // 5 u from Nav2's (15.5, 10), 5.5 from move_base's (15, 10)
  EXPECT_EQ(e.nav2, 5.0);
  EXPECT_EQ(e.move_base, 0.0);
}

TEST(EvaluateAgents, TheObserversActOnNoAlarmAndStepAsTheirRows) {
  const std::vector<EvaluatedAgent> agents = observer_agents();
  ASSERT_EQ(agents.size(), 2u);
  EXPECT_EQ(agents[0].name, "reactive");
  EXPECT_EQ(agents[1].name, "reactive+noise");
  for (const EvaluatedAgent& a : agents) EXPECT_TRUE(a.observer()) << a.name;
  EXPECT_FALSE(agents[1].row.has_value());
  EXPECT_TRUE(agents[1].behaviour.motor_noise);
  for (const char* closed : {"stasis+cyclic", "random", "progress+recovery", "reward-timeout"})
    EXPECT_FALSE(parse_evaluated_agent(closed)->observer()) << closed;
  EXPECT_FALSE(parse_evaluated_agent("sideways").has_value());
  // Stepping a row's behaviour gives the row's own step, bit for bit; motor noise moves the path.
  const ForagerModel model(paper_scenario());
  const Condition stasis = *parse_condition("stasis+noise");
  ForagerState a = model.make_state(5), b = model.make_state(5), c = model.make_state(5);
  for (int k = 0; k < 3000; ++k) {
    model.step(stasis, a);
    model.step(stasis.def(), b);
    model.step(agents[1].behaviour, c);
  }
  EXPECT_EQ(a.position.x, b.position.x);
  EXPECT_EQ(a.position.y, b.position.y);
  EXPECT_EQ(a.network.rate, b.network.rate);
  ForagerState r = model.make_state(5);
  for (int k = 0; k < 3000; ++k) model.step(agents[0].behaviour, r);
  EXPECT_NE(r.position.x, c.position.x);
}

TEST(EvaluateAgents, APinnedReactiveTraceIsOneStasisEpisodeAsTheClassifierSaysOfTheTrial) {
  // The reactive agent of the paper arena, trial 0 of seed 1: it ends pinned, and reproduce's
  // classifier calls the trial stasis. Its trace's last hopeless episode is stasis too.
  const ForagerModel model(paper_scenario());
  const Condition reactive = *parse_condition("reactive");
  const std::uint64_t seed = trial_seed(1, reactive, 0);
  const long long steps = 50000;
  ASSERT_EQ(run_trial(model, reactive, seed, steps).failure, Failure::stasis);
  ForagerState s = model.make_state(seed);
  Path p;
  for (long long k = 0; k < steps; ++k) {
    model.step(reactive, s);
    p.add(s.position.x, s.position.y, s.turn, s.taste > 0.0);
  }
  const std::vector<Episode> e = hopeless_episodes(outcome_labels(p.fed, 10000));
  ASSERT_FALSE(e.empty());
  EXPECT_EQ(e.back().end, steps - 10000);  // then censored
  EXPECT_EQ(episode_kind(p.x, p.y, p.turn, e.back().onset, e.back().end, model.scenario().classify),
            Failure::stasis);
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

// A small evaluation: two arenas, two traces of each observer agent, horizons of 30 and 120 s.
const char* kSmall =
    "evaluate --families paper,maze --arenas 1 --trials 2 --max-steps 6000 --horizons 30,120 "
    "--bootstrap 100";

TEST(EvaluateCommand, ScoresEveryDetectorAtEveryHorizonWithIntervals) {
  TempDir dir;
  const auto r = run_cli(std::string(kSmall) + " --threads 2 --out '" + (dir / "out").string() + "'");
  ASSERT_EQ(r.status, 0) << r.output;
  // The printed table is the one at the defaults.
  EXPECT_NE(r.output.find("H = 30 s: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("| nav2-progress | time > 10 s | "), std::string::npos) << r.output;
  const nlohmann::json doc = load(dir / "out" / "detectors.json");
  EXPECT_EQ(doc["traces"], 8);
  EXPECT_EQ(doc["labelling"]["rule"], "outcome");
  EXPECT_EQ(doc["labelling"]["horizons_s"], (nlohmann::json{30.0, 120.0}));
  EXPECT_NE(doc["labelling"]["traces"].get<std::string>().find("open loop"), std::string::npos);
  EXPECT_EQ(doc["labelling"]["kinds"]["stuck_extent"], 4.0);  // the classifier's, not 5 u
  ASSERT_EQ(doc["agents"].size(), 2u);
  EXPECT_EQ(doc["agents"][1]["name"], "reactive+noise");
  EXPECT_EQ(doc["agents"][1]["observer"], true);
  ASSERT_EQ(doc["arenas"].size(), 2u);
  EXPECT_EQ(doc["arenas"][1]["family"], "maze");
  ASSERT_EQ(doc["horizons"].size(), 2u);
  for (const nlohmann::json& h : doc["horizons"]) {
    const long long steps = h["steps"]["productive"].get<long long>() +
                            h["steps"]["hopeless"].get<long long>() +
                            h["steps"]["censored"].get<long long>();
    EXPECT_EQ(steps, doc["steps"].get<long long>());
    EXPECT_EQ(h["episodes"]["all"].get<long long>(),
              h["episodes"]["stasis"].get<long long>() + h["episodes"]["cycle"].get<long long>() +
                  h["episodes"]["other"].get<long long>());
    // Every reactive agent that does not finish has at least its last episode.
    EXPECT_GE(h["episodes"]["all"].get<long long>(), 8 - doc["finished_traces"].get<long long>());
  }
  // A longer horizon: fewer hopeless steps, more censored ones.
  EXPECT_LT(doc["horizons"][1]["steps"]["hopeless"].get<long long>(),
            doc["horizons"][0]["steps"]["hopeless"].get<long long>());
  EXPECT_GT(doc["horizons"][1]["steps"]["censored"].get<long long>(),
            doc["horizons"][0]["steps"]["censored"].get<long long>());
  std::vector<std::string> names;
  for (const nlohmann::json& d : doc["detectors"]) {
    names.push_back(d["name"]);
    ASSERT_EQ(d["at_default"].size(), 2u) << d["name"];
    for (std::size_t h = 0; h < 2; ++h) {
      // Raising a threshold flags no more: false alarms never rise, misses never fall.
      double fa = 2, miss = -1;
      for (const nlohmann::json& row : d["sweep"]) {
        const nlohmann::json& at = row["horizons"][h];
        const double f = at["false_alarm_rate"]["value"], m = at["miss_rate"]["value"];
        EXPECT_LE(f, fa) << d["name"];
        EXPECT_GE(m, miss) << d["name"];
        fa = f;
        miss = m;
        EXPECT_EQ(at["episodes"], doc["horizons"][h]["episodes"]["all"]);
        // The interval holds the estimate.
        for (const char* stat : {"false_alarm_rate", "miss_rate"}) {
          EXPECT_LE(at[stat]["low"].get<double>(), at[stat]["value"].get<double>()) << stat;
          EXPECT_GE(at[stat]["high"].get<double>(), at[stat]["value"].get<double>()) << stat;
        }
      }
    }
  }
  EXPECT_EQ(names,
            (std::vector<std::string>{"stasis", "interval-cycle", "recurrence",
                                      "gate-stasis+cyclic", "gate-stasis+recurrence",
                                      "nav2-progress", "move_base-oscillation", "reward-timeout"}));
  // The reward timeout flags 300 s after the last reward: every episode it catches, it catches
  // 300 s (and a step) after the onset, a meal; none shorter than that.
  const nlohmann::json& rt = detector(doc, "reward-timeout")["at_default"][1];
  if (!rt["median_latency_s"]["value"].is_null()) {
    EXPECT_NEAR(rt["median_latency_s"]["value"].get<double>(), 300.0, 0.2);
  }
  const std::string html = read_bytes(dir / "out" / "evaluate.html");
  EXPECT_NE(html.find("<td class=\"name\">nav2-progress</td>"), std::string::npos);
  EXPECT_NE(html.find("<h2>H = 120 s</h2>"), std::string::npos);
  EXPECT_NE(html.find("data:image/png;base64,iVBOR"), std::string::npos);
  // The figure alone, as embedded.
  EXPECT_NE(html.find(render::base64(read_bytes(dir / "out" / "evaluate.png"))), std::string::npos);
  // One thread gives the same file but for the command.
  const auto one = run_cli(std::string(kSmall) + " --threads 1 --out '" + (dir / "one").string() + "'");
  ASSERT_EQ(one.status, 0) << one.output;
  nlohmann::json a = doc, b = load(dir / "one" / "detectors.json");
  a.erase("command");
  b.erase("command");
  EXPECT_EQ(a, b);
}

TEST(EvaluateCommand, NamedClosedLoopAgentsAreSaidToBe) {
  TempDir dir;
  const auto r = run_cli(
      "evaluate --families paper --trials 1 --max-steps 2000 --horizons 30 --bootstrap 0 "
      "--conditions reactive,stasis+cyclic --out '" + (dir / "out").string() + "'");
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json doc = load(dir / "out" / "detectors.json");
  EXPECT_EQ(doc["agents"][1]["observer"], false);
  EXPECT_NE(doc["labelling"]["traces"].get<std::string>().find("closed loop"), std::string::npos);
  // The page says how to watch the stasis+cyclic traces.
  const std::string html = read_bytes(dir / "out" / "evaluate.html");
  EXPECT_NE(html.find("unstuck view --condition stasis+cyclic"), std::string::npos);
}

TEST(EvaluateCommand, BadInputExitsTwoNamingTheFlagAndWritesNothing) {
  TempDir dir;
  const std::string out = " --out '" + (dir / "out").string() + "'";
  struct Case {
    std::string args, flag;
  };
  for (const Case& c :
       {Case{"--horizons 0", "--horizons"}, Case{"--horizons 300,60", "--horizons"},
        Case{"--horizons 60,x", "--horizons"}, Case{"--horizons ''", "--horizons"},
        Case{"--max-steps 1000", "--max-steps"}, Case{"--families paper,cave", "--families"},
        Case{"--families maze,maze", "--families"}, Case{"--arenas 0", "--arenas"},
        Case{"--bootstrap -1", "--bootstrap"}, Case{"--conditions stasis,sideways", "--conditions"},
        Case{"--conditions stasis,stasis", "--conditions"}, Case{"--trials 0", "--trials"},
        Case{"--window 100", "--window"}}) {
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
      "evaluate --families paper --trials 1 --max-steps 2000 --horizons 30 --bootstrap 10 "
      "--conditions reactive --out '" +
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
