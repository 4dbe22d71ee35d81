// unstuck detect --fit: the same fit as fit_detectors on the log's columns, its constants written
// as scenario [detectors] tables that load back to the same bits, the detectors then run on the
// input with them, and bad flags refused with exit status 2 naming the flag.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_fixture.hpp"
#include "scenario_toml.hpp"
#include "unstuck/fit.hpp"
#include "unstuck/forager.hpp"

namespace unstuck {
namespace {

using testing::CliDirTest;
using testing::CliResult;

class CliFitTest : public CliDirTest {
 protected:
  CliFitTest() : CliDirTest("cli_fit_", 120) {}

  // A log of 3 random-walk sensors (and a step column the detectors skip), 30,000 rows.
  void write_walk(const std::string& name, std::uint64_t seed, std::vector<double>& values) {
    std::ofstream f(path(name));
    f << "step,a,b,c\n";
    std::uint64_t s = seed;
    double x[3] = {0, 0, 0};
    values.clear();
    for (int k = 0; k < 30'000; ++k) {
      f << k;
      for (double& xi : x) {
        s = s * 6364136223846793005ULL + 1442695040888963407ULL;
        xi += 0.01 * (static_cast<double>(s >> 11) * 0x1.0p-53 - 0.5);
        f << ',' << format_double(xi);
        values.push_back(xi);
      }
      f << '\n';
    }
  }
};

TEST_F(CliFitTest, WritesTheFittedTablesWhichLoadBackAsTheSameConstants) {
  std::vector<double> values;
  write_walk("normal.csv", 1, values);
  const CliResult r = run({"detect", "--fit", path("normal.csv").string(), "--detection-time", "30",
                           "--write-detectors", path("det.toml").string()});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("held-out false alarms"), std::string::npos) << r.err;
  FitOptions o;
  o.detection_time = 30.0;
  const Recording rec{values, std::vector<double>(values.size() / 3, 0.0)};
  const FitResult f = fit_detectors({&rec, 1}, 3, 0.1, o);
  const Scenario s = load_scenario(path("det.toml"));
  EXPECT_EQ(s.detectors.stasis, f.params.stasis);
  EXPECT_EQ(s.detectors.cycle, f.params.cycle);
  EXPECT_EQ(s.detectors.gate, f.params.gate);
  EXPECT_EQ(s.detectors.recurrence, f.params.recurrence);
  EXPECT_EQ(s.dt, 0.1);
  // Without --write-detectors and with no input, the tables go to standard output.
  const CliResult out =
      run({"detect", "--fit", path("normal.csv").string(), "--detection-time", "30"});
  ASSERT_EQ(out.status, 0) << out.err;
  std::ifstream written(path("det.toml"));
  std::stringstream text;
  text << written.rdbuf();
  EXPECT_EQ(out.out, text.str());
}

TEST_F(CliFitTest, RunsTheFittedDetectorsOnTheInput) {
  std::vector<double> values;
  write_walk("normal.csv", 1, values);
  // The input: the same walk, then its last row held for 600 steps (60 s): stuck.
  {
    std::ifstream in(path("normal.csv"));
    std::ofstream f(path("stuck.csv"));
    std::string line, last;
    while (std::getline(in, line)) {
      f << line << '\n';
      last = line;
    }
    const std::string rest = last.substr(last.find(','));
    for (int k = 0; k < 600; ++k) f << 30'000 + k << rest << '\n';
  }
  const CliResult r =
      run({"detect", path("stuck.csv").string(), "--fit", path("normal.csv").string(),
           "--detection-time", "30", "--output", path("levels.csv").string()});
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream levels(path("levels.csv"));
  std::string line;
  std::getline(levels, line);
  EXPECT_EQ(line, "step,stasis,cyclic,gate");
  long long first_flag = -1;
  while (std::getline(levels, line)) {
    const long long step = std::stoll(line.substr(0, line.find(',')));
    const double sigma = std::stod(line.substr(line.find(',') + 1));
    if (step >= 30'000 && sigma > 0.5 && first_flag < 0) first_flag = step - 30'000;
  }
  ASSERT_GE(first_flag, 0);
  EXPECT_LE(static_cast<double>(first_flag) * 0.1, 30.0);
}

TEST_F(CliFitTest, BadFlagsAreRefusedNamingThem) {
  std::vector<double> values;
  write_walk("normal.csv", 1, values);
  const std::string normal = path("normal.csv").string();
  CliResult r = run({"detect", "--fit", normal});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--detection-time: expected a time in seconds"), std::string::npos) << r.err;
  r = run({"detect", "--fit", normal, "--detection-time", "0.5"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--detection-time: expected"), std::string::npos) << r.err;
  r = run({"detect", "--fit", normal, "--detection-time", "30", "--false-alarm-rate", "2"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--false-alarm-rate: expected a value in (0, 1)"), std::string::npos)
      << r.err;
  r = run({"detect", "--fit", path("missing.csv").string(), "--detection-time", "30"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("missing.csv"), std::string::npos) << r.err;
  r = run({"detect", normal, "--detection-time", "30"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--detection-time: expected --fit NORMAL.csv with it"), std::string::npos)
      << r.err;
  // The tables may not be written over the log they are fitted to.
  const auto before = std::filesystem::file_size(path("normal.csv"));
  r = run({"detect", "--fit", normal, "--detection-time", "30", "--write-detectors", normal});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--write-detectors"), std::string::npos) << r.err;
  EXPECT_EQ(std::filesystem::file_size(path("normal.csv")), before);
  r = run({"detect"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("input: expected a sensor log CSV"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(path("det.toml")));
}

}  // namespace
}  // namespace unstuck
