// Whole-program tests of the `unstuck` binary: scenario, run, reproduce and detect, with their
// outputs checked for schema and consistency (never for calibrated numbers), and their errors
// (exit status 2 and a message naming the flag, file, row or key).
#include <sys/wait.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <optional>
#include <string>
#include <vector>

#include "results_json.hpp"
#include "scenario_toml.hpp"
#include "test_scenarios.hpp"
#include "unstuck/detectors.hpp"
#include "unstuck/experiment.hpp"
#include "unstuck/forager.hpp"

namespace unstuck {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

std::string quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
}

struct Outcome {
  int status = -1;
  std::string out;
  std::string err;
};

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = unstuck::testing::scratch_dir(std::string("cli_") + info->name());
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }

  fs::path path(const std::string& name) const { return dir_ / name; }

  // Runs `unstuck ARGS` (arguments already shell-quoted where needed) in the test directory.
  Outcome run(const std::string& args) const {
    const fs::path out = dir_ / ".stdout", err = dir_ / ".stderr";
    const std::string command = "cd " + quote(dir_.string()) + " && " + quote(UNSTUCK_BIN) +
                                " " + args + " </dev/null >" + quote(out.string()) + " 2>" +
                                quote(err.string());
    const int rc = std::system(command.c_str());
    Outcome o;
    o.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    o.out = slurp(out);
    o.err = slurp(err);
    return o;
  }

  // Expects exit status 2 and every needle in stderr.
  void expect_usage_error(const std::string& args, const std::vector<std::string>& needles) const {
    const Outcome o = run(args);
    EXPECT_EQ(o.status, 2) << "unstuck " << args << "\nstderr: " << o.err;
    for (const std::string& n : needles) {
      EXPECT_NE(o.err.find(n), std::string::npos)
          << "unstuck " << args << ": stderr lacks '" << n << "':\n" << o.err;
    }
  }

  fs::path dir_;
};

std::vector<std::string> split(const std::string& line, char sep = ',') {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, sep)) cells.push_back(cell);
  if (!line.empty() && line.back() == sep) cells.push_back("");
  return cells;
}

// The number on the "steps" line of `unstuck run`'s summary; -1 if there is none.
long long printed_steps(const std::string& out) {
  const std::size_t at = out.find("\nsteps ");
  if (at == std::string::npos) return -1;
  return std::stoll(out.substr(out.find_first_of("0123456789", at)));
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) lines.push_back(line);
  }
  return lines;
}

double number(const std::string& cell) {
  char* end = nullptr;
  const double v = std::strtod(cell.c_str(), &end);
  EXPECT_TRUE(end != cell.c_str() && *end == '\0') << "not a number: '" << cell << "'";
  return v;
}

// ---- scenario ------------------------------------------------------------------------------

TEST_F(Cli, ScenarioWriteThenCheck) {
  const Outcome w = run("scenario --write paper.toml");
  ASSERT_EQ(w.status, 0) << w.err;
  ASSERT_TRUE(fs::exists(path("paper.toml")));
  EXPECT_TRUE(load_scenario(path("paper.toml")) == paper_scenario());
  const Outcome c = run("scenario --check paper.toml");
  EXPECT_EQ(c.status, 0) << c.err;
  EXPECT_NE(c.out.find("valid"), std::string::npos) << c.out;
  // The written file is accepted by the commands that take --scenario.
  const Outcome r = run("run --condition reactive --max-steps 50 --scenario paper.toml");
  EXPECT_EQ(r.status, 0) << r.err;
}

TEST_F(Cli, ScenarioCheckReportsFileLineAndKey) {
  spit(path("bad.toml"), "# a bad body\n[body]\nradius = -1.0\n");
  expect_usage_error("scenario --check bad.toml", {"bad.toml:3:", "body.radius"});
  spit(path("unknown.toml"), "[body]\nwingspan = 2.0\n");
  expect_usage_error("scenario --check unknown.toml", {"unknown.toml:2:", "body.wingspan"});
  spit(path("syntax.toml"), "[body\n");
  expect_usage_error("scenario --check syntax.toml", {"syntax.toml:1:"});
  expect_usage_error("scenario --check missing.toml", {"missing.toml"});
  expect_usage_error("run --condition reactive --scenario bad.toml", {"bad.toml:3:", "body.radius"});
  expect_usage_error("scenario", {});                                   // needs one of the two
  expect_usage_error("scenario --write a.toml --check b.toml", {});    // not both
}

// ---- run -----------------------------------------------------------------------------------

TEST_F(Cli, RunWritesOneTraceRowPerStep) {
  const Outcome o = run("run --condition stasis+cyclic --max-steps 2000 --trace t.csv");
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_NE(o.out.find("stasis+cyclic"), std::string::npos) << o.out;
  const std::vector<std::string> lines = lines_of(slurp(path("t.csv")));
  ASSERT_GE(lines.size(), 2u);
  const std::vector<std::string> header = split(lines[0]);
  std::map<std::string, std::size_t> col;
  for (std::size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
  for (const char* name :
       {"step", "x", "y", "heading", "stasis", "cyclic", "gate", "patches_left"}) {
    ASSERT_TRUE(col.count(name)) << "trace header lacks " << name << ": " << lines[0];
  }
  // The summary's step count.
  const long long steps = printed_steps(o.out);
  ASSERT_GE(steps, 1) << o.out;
  ASSERT_LE(steps, 2000);
  // Rows: the start (step 0) and then one per step, numbered consecutively.
  ASSERT_EQ(static_cast<long long>(lines.size()) - 1, steps + 1);
  double previous_patches = 1e9;
  for (std::size_t r = 1; r < lines.size(); ++r) {
    const std::vector<std::string> cells = split(lines[r]);
    ASSERT_EQ(cells.size(), header.size()) << "row " << r;
    EXPECT_EQ(number(cells[col["step"]]), static_cast<double>(r - 1));
    for (const std::string& c : cells) EXPECT_TRUE(std::isfinite(number(c))) << "row " << r;
    const double sigma = number(cells[col["stasis"]]), c = number(cells[col["cyclic"]]);
    EXPECT_GE(sigma, 0.0);
    EXPECT_LE(sigma, 1.0);
    EXPECT_GE(c, 0.0);
    EXPECT_LE(c, 1.0);
    EXPECT_GE(number(cells[col["gate"]]), 0.0);
    const double patches = number(cells[col["patches_left"]]);
    EXPECT_LE(patches, previous_patches);
    EXPECT_EQ(patches, std::floor(patches));
    previous_patches = patches;
  }
  // The same command gives the same trace.
  const Outcome again = run("run --condition stasis+cyclic --max-steps 2000 --trace t2.csv");
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_EQ(slurp(path("t.csv")), slurp(path("t2.csv")));
}

// A failed trial's summary says what the classifier saw: a reactive agent pinned against the
// barrier is stasis, in a box of (about) nothing, over the steps it watched.
TEST_F(Cli, RunSaysWhatTheFailureClassifierSaw) {
  const Outcome r = run("run --condition reactive --seed 1 --trial 0 --max-steps 30000");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("failure        stasis (last 20000 steps: within a "), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find(" returns to their first pose)"), std::string::npos) << r.out;
  const Outcome found = run("run --condition stasis+cyclic --seed 1 --trial 0");
  ASSERT_EQ(found.status, 0) << found.err;
  EXPECT_EQ(found.out.find("failure"), std::string::npos) << found.out;
}

TEST_F(Cli, RunErrors) {
  expect_usage_error("run --condition sideways", {"--condition", "sideways"});
  expect_usage_error("run", {"--condition"});
  expect_usage_error("run --condition reactive --max-steps 0", {"--max-steps"});
  expect_usage_error("run --condition reactive --max-steps many", {"--max-steps"});
  expect_usage_error("run --condition reactive --trial -1", {"--trial"});
  expect_usage_error("run --condition reactive --bogus", {"--bogus"});
  expect_usage_error("run --condition reactive --scenario nowhere.toml", {"nowhere.toml"});
  expect_usage_error("fly", {"fly"});
}

// ---- conditions ----------------------------------------------------------------------------

// The command, the help texts and the errors list the condition table, whatever it holds.
TEST_F(Cli, ConditionsPrintsTheTable) {
  const Outcome j = run("conditions --json");
  ASSERT_EQ(j.status, 0) << j.err;
  EXPECT_EQ(json::parse(j.out), json::parse(conditions_to_json().dump()));
  const Outcome t = run("conditions");
  ASSERT_EQ(t.status, 0) << t.err;
  std::string names;
  for (const ConditionDef& d : condition_table()) {
    EXPECT_NE(t.out.find("\n" + std::string(d.name) + " "), std::string::npos) << d.name;
    names += (names.empty() ? "" : ",") + std::string(d.name);
  }
  // Its columns line up, however long the longest name: every row (the header's too) has the
  // paper's columns' bar at the same place and the same length.
  std::istringstream lines(t.out);
  std::string header;
  std::getline(lines, header);
  const std::size_t bar = header.find(" | ");
  ASSERT_NE(bar, std::string::npos) << header;
  for (std::size_t i = 0; i < condition_table().size(); ++i) {
    std::string row;
    ASSERT_TRUE(std::getline(lines, row));
    EXPECT_EQ(row.find(" | "), bar) << row;
    EXPECT_EQ(row.size(), header.size()) << row;
    // The strategy column starts where its header does.
    const std::string strategy(strategy_name(condition_table()[i].strategy));
    EXPECT_EQ(row.find(" " + strategy + " ") + 1, header.find("strategy")) << row;
  }
  const Outcome help = run("reproduce --help");
  EXPECT_NE(help.out.find("subset of: " + names + " "), std::string::npos) << help.out;
  const Outcome bad = run("run --condition sideways");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("(expected " + condition_choices() + ")"), std::string::npos) << bad.err;
  expect_usage_error("conditions --yaml", {"--yaml"});
}

// ---- reproduce -----------------------------------------------------------------------------

json load_json(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

void check_results_schema(const json& doc, int trials, long long max_steps, std::uint64_t seed) {
  for (const char* key : {"seed", "trials", "max_steps", "total_steps", "wall_seconds",
                          "conditions", "comparisons"}) {
    ASSERT_TRUE(doc.contains(key)) << "results.json lacks " << key;
  }
  EXPECT_EQ(doc["seed"].get<std::uint64_t>(), seed);
  EXPECT_EQ(doc["trials"].get<int>(), trials);
  EXPECT_EQ(doc["max_steps"].get<long long>(), max_steps);
  EXPECT_TRUE(doc["wall_seconds"].is_number());
  EXPECT_GE(doc["wall_seconds"].get<double>(), 0.0);
  ASSERT_TRUE(doc["conditions"].is_array());
  ASSERT_EQ(doc["conditions"].size(), paper_conditions().size());
  ASSERT_TRUE(doc.contains("starts"));
  const std::optional<Starts> parsed_starts = parse_starts(doc["starts"].get<std::string>());
  ASSERT_TRUE(parsed_starts.has_value()) << doc["starts"];
  const Starts starts = *parsed_starts;
  long long total = 0;
  for (std::size_t ci = 0; ci < paper_conditions().size(); ++ci) {
    const json& c = doc["conditions"][ci];
    for (const char* key : {"name", "trials", "found_all", "mean_steps", "sd_steps", "runs"})
      ASSERT_TRUE(c.contains(key)) << "condition lacks " << key;
    const Condition cond = paper_conditions()[ci];
    EXPECT_EQ(c["name"].get<std::string>(), cond.name());
    EXPECT_EQ(c["trials"].get<int>(), trials);
    ASSERT_EQ(c["runs"].size(), static_cast<std::size_t>(trials));
    int found = 0;
    double sum = 0.0;
    for (int i = 0; i < trials; ++i) {
      const json& r = c["runs"][static_cast<std::size_t>(i)];
      for (const char* key : {"trial", "seed", "found_all", "steps", "patches_eaten", "failure"})
        ASSERT_TRUE(r.contains(key)) << "run lacks " << key;
      EXPECT_EQ(r["trial"].get<int>(), i);
      EXPECT_EQ(r["seed"].get<std::uint64_t>(), trial_seed(seed, cond, i));
      EXPECT_EQ(r["start_seed"].get<std::uint64_t>(), start_seed(seed, cond, i, starts));
      const long long steps = r["steps"].get<long long>();
      EXPECT_GE(steps, 1);
      EXPECT_LE(steps, max_steps);
      total += steps;
      EXPECT_GE(r["patches_eaten"].get<int>(), 0);
      if (r["found_all"].get<bool>()) {
        ++found;
        sum += static_cast<double>(steps);
        EXPECT_TRUE(r["failure"].is_null());
      } else {
        ASSERT_TRUE(r["failure"].is_string());
        const std::string f = r["failure"].get<std::string>();
        EXPECT_TRUE(f == "stasis" || f == "cycle" || f == "other" || f == "numerical") << f;
        EXPECT_EQ(steps, max_steps);
      }
    }
    EXPECT_EQ(c["found_all"].get<int>(), found);
    if (found == 0) {
      EXPECT_TRUE(c["mean_steps"].is_null());
    } else {
      EXPECT_NEAR(c["mean_steps"].get<double>(), sum / found, 1e-9 * sum);
    }
    if (found < 2) {
      EXPECT_TRUE(c["sd_steps"].is_null());
    } else {
      EXPECT_GE(c["sd_steps"].get<double>(), 0.0);
    }
  }
  EXPECT_EQ(doc["total_steps"].get<long long>(), total);
  const std::size_t n = paper_conditions().size();
  ASSERT_EQ(doc["comparisons"].size(), n * (n - 1) / 2);
  std::set<std::pair<std::string, std::string>> pairs;
  for (const json& cmp : doc["comparisons"]) {
    for (const char* key : {"a", "b", "t", "df", "p"})
      ASSERT_TRUE(cmp.contains(key)) << "comparison lacks " << key;
    pairs.insert({cmp["a"].get<std::string>(), cmp["b"].get<std::string>()});
    if (!cmp["p"].is_null()) {
      EXPECT_GE(cmp["p"].get<double>(), 0.0);
      EXPECT_LE(cmp["p"].get<double>(), 1.0);
      EXPECT_GT(cmp["df"].get<double>(), 0.0);
      EXPECT_TRUE(cmp["t"].is_number());
    } else {
      EXPECT_TRUE(cmp["t"].is_null());
      EXPECT_TRUE(cmp["df"].is_null());
    }
  }
  EXPECT_EQ(pairs.size(), n * (n - 1) / 2);
}

TEST_F(Cli, ReproduceWritesPinnedSchemaIndependentOfThreadCount) {
  const Outcome one = run("reproduce --trials 3 --max-steps 3000 --seed 5 --threads 1 --out one");
  ASSERT_EQ(one.status, 0) << one.err;
  EXPECT_NE(one.out.find("Table 1"), std::string::npos) << one.out;
  EXPECT_NE(one.out.find("steps per second"), std::string::npos) << one.out;
  // With no --conditions, the paper's experiment: the rows with a paper row, no other.
  for (const Condition c : paper_conditions())
    EXPECT_NE(one.out.find(std::string(c.name())), std::string::npos);
  EXPECT_EQ(one.out.find("stasis+recurrence"), std::string::npos) << one.out;
  const Outcome two = run("reproduce --trials 3 --max-steps 3000 --seed 5 --threads 2 --out two");
  ASSERT_EQ(two.status, 0) << two.err;
  // One trial at a time instead of SIMD lanes, and at most four lanes instead of the widest.
  const Outcome scalar =
      run("reproduce --trials 3 --max-steps 3000 --seed 5 --threads 2 --lanes 1 --out scalar");
  ASSERT_EQ(scalar.status, 0) << scalar.err;
  const Outcome four =
      run("reproduce --trials 3 --max-steps 3000 --seed 5 --threads 2 --lanes 4 --out four");
  ASSERT_EQ(four.status, 0) << four.err;
  ASSERT_TRUE(fs::exists(path("one/results.json")));
  ASSERT_TRUE(fs::exists(path("two/results.json")));
  const json a = load_json(path("one/results.json")), b = load_json(path("two/results.json"));
  const json c = load_json(path("scalar/results.json"));
  const json d = load_json(path("four/results.json"));
  check_results_schema(a, 3, 3000, 5);
  check_results_schema(b, 3, 3000, 5);
  // Everything but timing and the command line is identical.
  for (const char* key : {"seed", "trials", "max_steps", "total_steps", "conditions",
                          "comparisons"}) {
    EXPECT_EQ(a[key], b[key]) << key;
    EXPECT_EQ(a[key], c[key]) << key;
    EXPECT_EQ(a[key], d[key]) << key;
  }
  // `run --seed S --trial I` replays trial I of that experiment.
  const json& stasis = a["conditions"][2];
  ASSERT_EQ(stasis["name"], "stasis");
  const Outcome r = run("run --condition stasis --seed 5 --trial 2 --max-steps 3000");
  ASSERT_EQ(r.status, 0) << r.err;
  const json& trial = stasis["runs"][2];
  EXPECT_NE(r.out.find(std::to_string(trial["seed"].get<std::uint64_t>())), std::string::npos)
      << r.out;
  EXPECT_EQ(printed_steps(r.out), trial["steps"].get<long long>()) << r.out;
  EXPECT_EQ(a["starts"], "independent");
  EXPECT_EQ(trial["start_seed"], trial["seed"]);
  EXPECT_NE(r.out.find("independent starts, start seed " +
                       std::to_string(trial["start_seed"].get<std::uint64_t>())),
            std::string::npos)
      << r.out;
}

// --starts shared: trial k of every condition starts from the same pose, and `run` with the
// same flag replays one of them from it.
TEST_F(Cli, SharedStartsAreRecordedAndReplayedByRun) {
  const Outcome rep =
      run("reproduce --trials 2 --max-steps 3000 --seed 5 --starts shared --out shared");
  ASSERT_EQ(rep.status, 0) << rep.err;
  const json doc = load_json(path("shared/results.json"));
  check_results_schema(doc, 2, 3000, 5);
  EXPECT_EQ(doc["starts"], "shared");
  for (const json& c : doc["conditions"])
    EXPECT_EQ(c["runs"][1]["start_seed"], doc["conditions"][0]["runs"][1]["start_seed"]);
  const json& trial = doc["conditions"][3]["runs"][1];
  ASSERT_EQ(doc["conditions"][3]["name"], "stasis+noise");
  const Outcome r =
      run("run --condition stasis+noise --seed 5 --trial 1 --max-steps 3000 --starts shared");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("shared starts, start seed " +
                       std::to_string(trial["start_seed"].get<std::uint64_t>())),
            std::string::npos)
      << r.out;
  EXPECT_EQ(printed_steps(r.out), trial["steps"].get<long long>()) << r.out;
}

TEST_F(Cli, ReproduceErrorsWriteNothing) {
  expect_usage_error("reproduce --trials 0 --out o1", {"--trials"});
  expect_usage_error("reproduce --trials -3 --out o1", {"--trials"});
  expect_usage_error("reproduce --trials three --out o1", {"--trials"});
  expect_usage_error("reproduce --max-steps 0 --out o1", {"--max-steps"});
  expect_usage_error("reproduce --threads -1 --out o1", {"--threads"});
  expect_usage_error("reproduce --lanes 3 --out o1", {"--lanes"});
  expect_usage_error("reproduce --seed -1 --out o1", {"--seed"});
  expect_usage_error("reproduce --conditions stasis,bogus --out o1", {"--conditions", "bogus"});
  expect_usage_error("reproduce --scenario nowhere.toml --out o1", {"nowhere.toml"});
  expect_usage_error("reproduce --frobnicate --out o1", {"--frobnicate"});
  EXPECT_FALSE(fs::exists(path("o1/results.json")));
}

// ---- detect --------------------------------------------------------------------------------

struct Sample {
  double a, b, reward;
};

std::vector<Sample> sensor_log() {
  std::vector<Sample> rows;
  for (int k = 0; k < 400; ++k) {
    // A slow oscillation, a plateau (stasis) and a reward in the middle.
    const double t = 0.1 * k;
    const bool plateau = k >= 150 && k < 300;
    rows.push_back({plateau ? 0.25 : 0.5 + 0.3 * std::sin(t), plateau ? 0.75 : 0.5 * std::cos(0.7 * t),
                    k == 320 ? 1.0 : 0.0});
  }
  return rows;
}

std::string csv_of(const std::vector<Sample>& rows, bool with_reward) {
  std::string text = with_reward ? "step,a,b,reward\n" : "time,a,b\n";
  for (std::size_t k = 0; k < rows.size(); ++k) {
    text += std::to_string(k) + "," + format_double(rows[k].a) + "," + format_double(rows[k].b);
    if (with_reward) text += "," + format_double(rows[k].reward);
    text += "\n";
  }
  return text;
}

struct Expected {
  std::vector<double> sigma, c, gate;
};

Expected detect_in_process(const std::vector<Sample>& rows, DetectorParams p, bool use_b,
                           bool use_reward) {
  StasisDetector stasis(p.stasis, use_b ? 2 : 1, p.dt);
  CycleDetector cycle(p.cycle, use_b ? 2 : 1, p.dt);
  Expected e;
  for (const Sample& s : rows) {
    std::vector<double> v{s.a};
    if (use_b) v.push_back(s.b);
    e.sigma.push_back(stasis.observe(v, use_reward ? s.reward : 0.0));
    e.c.push_back(cycle.observe(v));
    e.gate.push_back(gate_weight(p.gate, e.sigma.back(), e.c.back()));
  }
  return e;
}

DetectorParams forager_defaults() {
  DetectorParams p = paper_scenario().detectors;
  p.dt = paper_scenario().dt;
  return p;
}

void expect_detect_output(const std::string& out, const Expected& e) {
  const std::vector<std::string> lines = lines_of(out);
  ASSERT_EQ(lines.size(), e.sigma.size() + 1);  // header + one row per input row
  EXPECT_EQ(lines[0], "step,stasis,cyclic,gate");
  bool saw_stasis = false;
  for (std::size_t k = 0; k < e.sigma.size(); ++k) {
    const std::vector<std::string> cells = split(lines[k + 1]);
    ASSERT_EQ(cells.size(), 4u) << lines[k + 1];
    EXPECT_EQ(number(cells[0]), static_cast<double>(k));
    // Round-trip precision: the printed numbers are exactly the library's doubles.
    EXPECT_EQ(number(cells[1]), e.sigma[k]) << "row " << k;
    EXPECT_EQ(number(cells[2]), e.c[k]) << "row " << k;
    EXPECT_EQ(number(cells[3]), e.gate[k]) << "row " << k;
    saw_stasis = saw_stasis || e.sigma[k] > 0.0;
  }
  EXPECT_TRUE(saw_stasis);  // the log exercises the detector
}

TEST_F(Cli, DetectDefaultColumnsMatchTheLibrary) {
  const std::vector<Sample> rows = sensor_log();
  spit(path("log.csv"), csv_of(rows, true));
  const Outcome o = run("detect log.csv");
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_EQ(o.err.find("reward"), std::string::npos) << o.err;  // no note: there is one
  expect_detect_output(o.out, detect_in_process(rows, forager_defaults(), true, true));
  // --output writes the same to a file.
  const Outcome f = run("detect log.csv --output det.csv");
  ASSERT_EQ(f.status, 0) << f.err;
  EXPECT_EQ(slurp(path("det.csv")), o.out);
}

TEST_F(Cli, DetectSensorsRewardAndParameters) {
  const std::vector<Sample> rows = sensor_log();
  std::string text = "step,a,b,food\n";
  for (std::size_t k = 0; k < rows.size(); ++k) {
    text += std::to_string(k) + "," + format_double(rows[k].a) + "," + format_double(rows[k].b) +
            "," + format_double(rows[k].reward) + "\n";
  }
  spit(path("log.csv"), text);
  // Only column a, with the reward in 'food'.
  Outcome o = run("detect log.csv --sensors a --reward food");
  ASSERT_EQ(o.status, 0) << o.err;
  expect_detect_output(o.out, detect_in_process(rows, forager_defaults(), false, true));
  // Parameters given on the command line replace the defaults.
  DetectorParams p = forager_defaults();
  p.dt = 0.2;
  p.stasis.k2 = 0.5;
  p.stasis.tau_s = 0.02;
  p.cycle.window = 2.5;
  p.gate.tau_sigma = 0.25;
  p.gate.lambda = 1.0;
  o = run("detect log.csv --reward food --dt 0.2 --k2 0.5 --tau-s 0.02 --window 2.5 "
          "--tau-sigma 0.25 --lambda 1");
  ASSERT_EQ(o.status, 0) << o.err;
  expect_detect_output(o.out, detect_in_process(rows, p, true, true));
}

TEST_F(Cli, DetectReadsWindowsLineEndsAndByteOrderMark) {
  // Spreadsheets write CRLF line ends and often a UTF-8 byte order mark before the header.
  const std::vector<Sample> rows = sensor_log();
  const std::string lf = csv_of(rows, true);
  std::string crlf;
  for (char c : lf) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  spit(path("crlf.csv"), crlf);
  spit(path("bom.csv"), "\xEF\xBB\xBF" + crlf);
  const Expected expected = detect_in_process(rows, forager_defaults(), true, true);
  const Outcome a = run("detect crlf.csv");
  ASSERT_EQ(a.status, 0) << a.err;
  expect_detect_output(a.out, expected);
  const Outcome b = run("detect bom.csv");
  ASSERT_EQ(b.status, 0) << b.err;
  expect_detect_output(b.out, expected);  // 'step' is recognised, not taken as a sensor
}

TEST_F(Cli, DetectWithoutRewardColumnNotesIt) {
  const std::vector<Sample> rows = sensor_log();
  spit(path("log.csv"), csv_of(rows, false));  // columns time,a,b
  const Outcome o = run("detect log.csv");
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_NE(o.err.find("reward"), std::string::npos) << o.err;
  expect_detect_output(o.out, detect_in_process(rows, forager_defaults(), true, false));
}

TEST_F(Cli, DetectReadsATraceOfRun) {
  // A run trace is a valid sensor log (every column but step is taken as a sensor).
  ASSERT_EQ(run("run --condition stasis --max-steps 300 --trace t.csv").status, 0);
  const Outcome o = run("detect t.csv --sensors x,y,heading");
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_EQ(lines_of(o.out).size(), lines_of(slurp(path("t.csv"))).size());
}

TEST_F(Cli, DetectErrors) {
  spit(path("ragged.csv"), "step,a,b\n0,1,2\n1,1\n2,1,2\n");
  expect_usage_error("detect ragged.csv", {"ragged.csv:3", "columns"});
  spit(path("text.csv"), "step,a,b\n0,1,2\n1,1,2\n2,1,banana\n");
  expect_usage_error("detect text.csv", {"text.csv:4", "'b'", "banana"});
  spit(path("nan.csv"), "step,a,b\n0,1,nan\n");
  expect_usage_error("detect nan.csv", {"nan.csv:2", "'b'"});
  spit(path("empty.csv"), "");
  expect_usage_error("detect empty.csv", {"empty.csv"});
  spit(path("header.csv"), "step,a,b\n");
  expect_usage_error("detect header.csv", {"header.csv"});
  spit(path("only_step.csv"), "step,reward\n0,0\n");
  expect_usage_error("detect only_step.csv", {"only_step.csv"});
  spit(path("ok.csv"), "step,a,b\n0,1,2\n1,1,2\n");
  expect_usage_error("detect nowhere.csv", {"nowhere.csv"});
  expect_usage_error("detect ok.csv --sensors a,zzz", {"--sensors", "zzz"});
  expect_usage_error("detect ok.csv --reward prize", {"--reward", "prize"});
  expect_usage_error("detect ok.csv --tau-sigma 1.5", {"--tau-sigma"});
  expect_usage_error("detect ok.csv --dt 0", {"--dt"});
  expect_usage_error("detect ok.csv --window -1", {"--window"});
  expect_usage_error("detect ok.csv --lambda 0", {"--lambda"});
  expect_usage_error("detect ok.csv --k1 -0.5", {"--k1"});
  expect_usage_error("detect ok.csv --k1 fast", {"--k1"});
  expect_usage_error("detect ok.csv --bogus 3", {"--bogus"});
  expect_usage_error("detect", {"input"});
  // A failed detect leaves no partial output file.
  expect_usage_error("detect text.csv --output partial.csv", {"text.csv:4"});
  EXPECT_FALSE(fs::exists(path("partial.csv")));
}

}  // namespace
}  // namespace unstuck
