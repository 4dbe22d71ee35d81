// Whole-program tests of `unstuck detect --cycle-detector`: the recurrence
// detector's output against the library's, the interval detector's output unchanged by the
// flag, the recurrence constants' flags and their refusals (exit 2 naming the flag, nothing
// written), streaming in constant memory, and the scenario section through the CLI.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "cli_process.hpp"
#include "scenario_toml.hpp"
#include "scratch_dir.hpp"
#include "unstuck/detectors.hpp"
#include "unstuck/forager.hpp"
#include "unstuck/random.hpp"

namespace unstuck {
namespace {

using testing::CliResult;
using testing::read_text;
using testing::run_cli;
using testing::write_text;
namespace fs = std::filesystem;

struct Row {
  double a, b, reward;
};

// Two sensors looping with a lap time drawn in [0.6, 1.4]·45 s, then held still, then
// drifting away: returns, stasis and no returns in one log.
std::vector<Row> looping_log() {
  Rng rng(11);
  std::vector<Row> rows;
  while (rows.size() < 6000) {
    const auto steps = static_cast<long long>(std::lround(450 * rng.uniform(0.6, 1.4)));
    for (long long k = 0; k < steps; ++k) {
      const double phi = 2 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(steps);
      rows.push_back({0.4 + 0.03 * std::cos(phi), 0.5 + 0.03 * std::sin(phi), 0.0});
    }
  }
  const Row held = rows.back();
  for (int k = 0; k < 1500; ++k) rows.push_back(held);
  for (int k = 0; k < 1500; ++k)
    rows.push_back({held.a + 0.0005 * k, held.b - 0.0002 * k, k == 700 ? 1.0 : 0.0});
  return rows;
}

std::string csv_of(const std::vector<Row>& rows) {
  std::string text = "step,a,b,reward\n";
  for (std::size_t k = 0; k < rows.size(); ++k) {
    text += std::to_string(k) + "," + format_double(rows[k].a) + "," + format_double(rows[k].b) +
            "," + format_double(rows[k].reward) + "\n";
  }
  return text;
}

DetectorParams forager_defaults() {
  DetectorParams p = paper_scenario().detectors;
  p.dt = paper_scenario().dt;
  return p;
}

// detect's rows (step, stasis, cyclic, gate) as the library computes them with the recurrence
// detector behind `cyclic`.
std::vector<std::array<double, 4>> expected_rows(const std::vector<Row>& rows,
                                                 const DetectorParams& p) {
  StasisDetector stasis(p.stasis, 2, p.dt);
  RecurrenceDetector recurrence(p.recurrence, 2, p.dt);
  std::vector<std::array<double, 4>> out;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const std::vector<double> s = {rows[k].a, rows[k].b};
    const double sigma = stasis.observe(s, rows[k].reward);
    const double r = recurrence.observe(s);
    out.push_back({static_cast<double>(k), sigma, r, gate_weight(p.gate, sigma, r)});
  }
  return out;
}

std::vector<std::array<double, 4>> parsed(const std::string& out) {
  std::istringstream in(out);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "step,stasis,cyclic,gate");
  std::vector<std::array<double, 4>> rows;
  while (std::getline(in, line)) {
    std::array<double, 4> v{};
    std::istringstream cells(line);
    std::string cell;
    for (double& x : v) {
      std::getline(cells, cell, ',');
      x = std::strtod(cell.c_str(), nullptr);
    }
    rows.push_back(v);
  }
  return rows;
}

class CliRecurrence : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::scratch_dir("cli_recurrence");
    log_ = (dir_ / "log.csv").string();
    write_text(log_, csv_of(looping_log()));
  }
  void TearDown() override { fs::remove_all(dir_); }
  CliResult detect(std::vector<std::string> flags) const {
    flags.insert(flags.begin(), {"detect", log_});
    return run_cli(flags, dir_);
  }
  fs::path dir_;
  std::string log_;
};

TEST_F(CliRecurrence, RecurrenceDetectorFillsTheCyclicColumnAndFeedsTheGate) {
  const CliResult r = detect({"--cycle-detector", "recurrence"});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto got = parsed(r.out);
  const auto want = expected_rows(looping_log(), forager_defaults());
  ASSERT_EQ(got.size(), want.size());
  std::size_t top = 0;
  for (std::size_t k = 0; k < got.size(); ++k) {
    // Round-trip precision: the printed numbers are exactly the library's doubles.
    ASSERT_EQ(got[k], want[k]) << "row " << k;
    if (got[k][2] > got[top][2]) top = k;
  }
  EXPECT_GT(got[top][2], 0.5);    // the loop is caught ...
  EXPECT_GT(got[top][3], 0.0);    // ... and opens the gate
  EXPECT_EQ(got.back()[2], 0.0);  // held still, then drifting: the level falls back to 0
}

TEST_F(CliRecurrence, IntervalIsTheDefaultAndItsOutputDoesNotChange) {
  const CliResult by_default = detect({});
  const CliResult interval = detect({"--cycle-detector", "interval"});
  // Recurrence constants, even odd ones, do not touch the interval detector's output.
  const CliResult with_constants =
      detect({"--cycle-detector", "interval", "--recurrence-slots", "7", "--recurrence-lag", "1"});
  ASSERT_EQ(by_default.status, 0) << by_default.err;
  EXPECT_EQ(interval.out, by_default.out);
  EXPECT_EQ(with_constants.out, by_default.out);
  const CliResult recurrence = detect({"--cycle-detector", "recurrence"});
  EXPECT_NE(recurrence.out, by_default.out);
  // The default is the library's CycleDetector.
  const auto got = parsed(by_default.out);
  const DetectorParams p = forager_defaults();
  StasisDetector stasis(p.stasis, 2, p.dt);
  CycleDetector cycle(p.cycle, 2, p.dt);
  const std::vector<Row> rows = looping_log();
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const std::vector<double> s = {rows[k].a, rows[k].b};
    const double sigma = stasis.observe(s, rows[k].reward);
    const double c = cycle.observe(s);
    ASSERT_EQ(got[k][2], c) << "row " << k;
    ASSERT_EQ(got[k][3], gate_weight(p.gate, sigma, c)) << "row " << k;
  }
}

TEST_F(CliRecurrence, FlagsSetTheRecurrenceConstants) {
  const CliResult r = detect({"--cycle-detector", "recurrence", "--dt", "0.2", "--recurrence-slots",
                              "32", "--recurrence-stride", "8", "--recurrence-lag", "9.5",
                              "--recurrence-tolerance", "0.002", "--recurrence-excursion", "0.015",
                              "--recurrence-growth", "0.03", "--recurrence-decay", "0.004"});
  ASSERT_EQ(r.status, 0) << r.err;
  DetectorParams p = forager_defaults();
  p.dt = 0.2;
  p.recurrence = {32, 8, 9.5, 0.002, 0.015, 0.03, 0.004};
  const auto want = expected_rows(looping_log(), p);
  EXPECT_EQ(parsed(r.out), want);
  // Not the defaults' output.
  EXPECT_NE(want, expected_rows(looping_log(), forager_defaults()));
}

TEST_F(CliRecurrence, BadConstantsExitTwoNamingTheFlagAndWriteNothing) {
  struct Case {
    std::vector<std::string> flags;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"--cycle-detector", "fourier"}, "--cycle-detector: expected interval or recurrence"},
      {{"--recurrence-slots", "0"}, "--recurrence-slots: expected an integer in [1, 4096]"},
      {{"--recurrence-slots", "2.5"}, "--recurrence-slots"},
      {{"--recurrence-stride", "-3"}, "--recurrence-stride: expected an integer in [1, 1000000]"},
      // 64 slots · 20 samples · 0.1 s: the ring remembers 128 s.
      {{"--recurrence-lag", "128"},
       "--recurrence-lag: expected a value >= 0 and below the ring's "
       "memory slots*stride*dt = 128 s at dt = 0.1 s, got 128"},
      {{"--recurrence-slots", "10", "--recurrence-lag", "25"}, "--recurrence-lag"},
      {{"--recurrence-lag", "-1"}, "--recurrence-lag"},
      {{"--recurrence-tolerance", "0"}, "--recurrence-tolerance: expected a finite value > 0"},
      {{"--recurrence-tolerance", "nan"}, "--recurrence-tolerance"},
      {{"--recurrence-excursion", "0.0001"},
       "--recurrence-excursion: expected a finite value >= "
       "tolerance"},
      {{"--recurrence-growth", "-1"}, "--recurrence-growth: expected a finite value >= 0"},
      {{"--recurrence-decay", "inf"}, "--recurrence-decay: expected a finite value >= 0"},
  };
  const std::string out = (dir_ / "out.csv").string();
  for (const Case& c : cases) {
    for (const char* detector : {"recurrence", "interval"}) {
      std::vector<std::string> flags = {"--output", out};
      if (c.flags[0] != "--cycle-detector")
        flags.insert(flags.end(), {"--cycle-detector", detector});
      flags.insert(flags.end(), c.flags.begin(), c.flags.end());
      const CliResult r = detect(flags);
      EXPECT_EQ(r.status, 2) << c.flags[0] << " " << detector << "\n" << r.err;
      EXPECT_NE(r.err.find(c.message), std::string::npos)
          << "expected '" << c.message << "' in: " << r.err;
      EXPECT_FALSE(fs::exists(out)) << c.flags[0];
    }
  }
}

TEST_F(CliRecurrence, HugeLogIsStreamedInConstantMemory) {
  std::string asan = std::getenv("ASAN_OPTIONS") ? std::getenv("ASAN_OPTIONS") : "";
  ::setenv("ASAN_OPTIONS", (asan + (asan.empty() ? "" : ":") + "quarantine_size_mb=0").c_str(), 1);
#if defined(__SANITIZE_ADDRESS__) || !defined(NDEBUG)
  const long big = 200'000;
#else
  const long big = 1'000'000;
#endif
  const long small = big / 100;
  auto write_log = [](const fs::path& p, long rows) {
    std::ofstream out(p);
    out << "step,a,b,c,reward\n";
    for (long i = 0; i < rows; ++i)
      out << i << ',' << 0.4 + 0.03 * std::cos(0.002 * static_cast<double>(i)) << ','
          << 0.5 + 0.03 * std::sin(0.002 * static_cast<double>(i)) << ',' << (i % 977) * 1e-4
          << ",0\n";
  };
  write_log(dir_ / "small.csv", small);
  write_log(dir_ / "big.csv", big);
  const CliResult a =
      run_cli({"detect", (dir_ / "small.csv").string(), "--cycle-detector", "recurrence"}, dir_);
  const CliResult b =
      run_cli({"detect", (dir_ / "big.csv").string(), "--cycle-detector", "recurrence"}, dir_);
  ::setenv("ASAN_OPTIONS", asan.c_str(), 1);
  ASSERT_EQ(a.status, 0) << a.err;
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_EQ(std::count(b.out.begin(), b.out.end(), '\n'), big + 1);
  EXPECT_LT(b.max_rss_kib - a.max_rss_kib, 4 * 1024)
      << "small " << a.max_rss_kib << " KiB, big " << b.max_rss_kib << " KiB";
}

TEST_F(CliRecurrence, ScenarioSectionIsWrittenSetAndChecked) {
  const std::string written = (dir_ / "s.toml").string();
  const CliResult w =
      run_cli({"scenario", "--write", written, "--set", "detectors.recurrence.lag=30", "--set",
               "detectors.recurrence.stride=25"},
              dir_);
  ASSERT_EQ(w.status, 0) << w.err;
  const Scenario s = load_scenario(written);
  EXPECT_EQ(s.detectors.recurrence.lag, 30.0);
  EXPECT_EQ(s.detectors.recurrence.stride, 25);
  EXPECT_EQ(run_cli({"scenario", "--check", written}, dir_).status, 0);
  const CliResult bad = run_cli(
      {"scenario", "--write", (dir_ / "t.toml").string(), "--set", "detectors.recurrence.lag=500"},
      dir_);
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("--set detectors.recurrence.lag=500: detectors.recurrence.lag: expected"),
            std::string::npos)
      << bad.err;
  EXPECT_FALSE(fs::exists(dir_ / "t.toml"));
  write_text(dir_ / "u.toml", "[detectors.recurrence]\nstride = 0\n");
  const CliResult c = run_cli({"scenario", "--check", (dir_ / "u.toml").string()}, dir_);
  EXPECT_EQ(c.status, 2);
  EXPECT_NE(c.err.find("u.toml:2:10: detectors.recurrence.stride: expected an integer"),
            std::string::npos)
      << c.err;
}

}  // namespace
}  // namespace unstuck
