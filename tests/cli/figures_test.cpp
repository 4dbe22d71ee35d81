// The CLI's figure output: reproduce writes every figure and report.html; run --figure and
// render TRACE --figure draw a path; bad figure names and traces exit 2 with a message.
#include <gtest/gtest.h>

#include <set>

#include "arena_figure.hpp"
#include "atomic_file.hpp"
#include "path_record.hpp"
#include "render_fixtures.hpp"
#include "scenario_toml.hpp"

namespace unstuck::render {
namespace {

using testing::run_cli;
using testing::TempDir;

class FiguresCli : public ::testing::Test {
 protected:
  FiguresCli() {
    write_file_atomically(dir_ / "tiny.toml", scenario_to_toml(testing::tiny_scenario()));
  }
  std::string scenario() const { return " --scenario '" + (dir_ / "tiny.toml").string() + "'"; }
  std::string q(const std::string& name) const { return "'" + (dir_ / name).string() + "'"; }
  TempDir dir_;
};

TEST_F(FiguresCli, ReproduceWritesEveryFigureAsSvgAndPngAndTheReport) {
  const auto r = run_cli("reproduce --trials 2 --max-steps 2000 --threads 1" + scenario() +
                         " --out " + q("out"));
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* id : {"arena", "path-reactive", "path-random", "path-stasis",
                         "path-stasis+noise", "path-stasis+cyclic", "timeline-stasis+cyclic",
                         "times"}) {
    SCOPED_TRACE(id);
    testing::expect_valid_figure_files(dir_ / "out" / "figures" / (std::string(id) + ".svg"),
                                       dir_ / "out" / "figures" / (std::string(id) + ".png"));
  }
  EXPECT_TRUE(std::filesystem::exists(dir_ / "out" / "report.html"));
  EXPECT_NE(r.output.find("report.html"), std::string::npos);
  // Written atomically: no temporaries left behind.
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir_ / "out"))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST_F(FiguresCli, ReproduceOfOneConditionDrawsOnlyItsPath) {
  const auto r = run_cli("reproduce --trials 2 --max-steps 1500 --conditions random" +
                         scenario() + " --out " + q("one"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir_ / "one" / "figures" / "path-random.png"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "one" / "figures" / "path-stasis.png"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "one" / "figures" / "timeline-stasis+cyclic.png"));
  EXPECT_TRUE(std::filesystem::exists(dir_ / "one" / "figures" / "times.svg"));
}

// Workers re-run the drawn trials and encode the PNGs while one thread draws every figure in
// order: the files are the same bytes for any --threads. (An SVG carries the surface numbers
// Cairo counts over the whole process, so drawing out of order, or on several threads, would
// show here.) Seed 24 draws four failed trials, stasis+cyclic's before the timeline.
TEST_F(FiguresCli, ReproduceFiguresAreTheSameBytesForAnyThreadCount) {
  for (const std::string threads : {"1", "2", "3"}) {
    const auto r = run_cli("reproduce --trials 3 --max-steps 20000 --seed 24 --threads " + threads +
                           " --out " + q("t" + threads));
    ASSERT_EQ(r.status, 0) << r.output;
  }
  std::set<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir_ / "t1" / "figures"))
    names.insert(e.path().filename().string());
  EXPECT_EQ(names.size(), 24u);
  EXPECT_EQ(names.count("path-stasis+cyclic-failure.svg"), 1u);
  for (const std::string threads : {"2", "3"}) {
    std::size_t files = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir_ / ("t" + threads) / "figures")) {
      ++files;
      const std::string name = e.path().filename().string();
      EXPECT_EQ(names.count(name), 1u) << name;
      EXPECT_TRUE(testing::read_bytes(e.path()) ==
                  testing::read_bytes(dir_ / "t1" / "figures" / name))
          << name << " differs between --threads 1 and --threads " << threads;
    }
    EXPECT_EQ(files, names.size());
  }
}

TEST_F(FiguresCli, RunFigureAndRenderOfItsTraceDrawTheSamePath) {
  const auto r = run_cli("run --condition stasis+cyclic --seed 3 --max-steps 3000" + scenario() +
                         " --trace " + q("t.csv") + " --figure " + q("run.png"));
  ASSERT_EQ(r.status, 0) << r.output;
  const auto s = run_cli("render " + q("t.csv") + " --figure " + q("render.png") + scenario());
  ASSERT_EQ(s.status, 0) << s.output;
  const auto v = run_cli("render " + q("t.csv") + " --figure " + q("render.svg") + scenario() +
                         " --timeline " + q("timeline.svg"));
  ASSERT_EQ(v.status, 0) << v.output;
  testing::expect_valid_figure_files(dir_ / "render.svg", dir_ / "render.png");
  const auto t = run_cli("render " + q("t.csv") + " --figure " + q("r2.svg") + scenario() +
                         " --timeline " + q("timeline.png"));
  ASSERT_EQ(t.status, 0) << t.output;
  testing::expect_valid_figure_files(dir_ / "timeline.svg", dir_ / "timeline.png");
  // Same size; the path pixels agree (titles and captions differ, so compare the arena only).
  cairo_surface_t* a = cairo_image_surface_create_from_png((dir_ / "run.png").c_str());
  cairo_surface_t* b = cairo_image_surface_create_from_png((dir_ / "render.png").c_str());
  ASSERT_EQ(cairo_image_surface_get_width(a), cairo_image_surface_get_width(b));
  ASSERT_EQ(cairo_image_surface_get_height(a), cairo_image_surface_get_height(b));
  const ArenaLayout l = arena_layout(testing::tiny_scenario());
  long differ = 0, total = 0;
  for (int y = static_cast<int>(l.arena.top * 2); y < l.arena.bottom * 2; y += 3) {
    for (int x = static_cast<int>(l.arena.left * 2); x < l.arena.right * 2; x += 3) {
      ++total;
      differ += testing::colour_distance(testing::pixel(a, x, y), testing::pixel(b, x, y)) > 0.1;
    }
  }
  cairo_surface_destroy(a);
  cairo_surface_destroy(b);
  EXPECT_LT(static_cast<double>(differ) / total, 0.002) << differ << " of " << total;
}

TEST_F(FiguresCli, UnknownFigureFormatIsExit2NamingTheFlag) {
  const auto r = run_cli("run --condition random --max-steps 10 --figure " + q("x.jpg"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--figure"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(".svg or .png"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "x.jpg"));
  write_file_atomically(dir_ / "t.csv", "step,x,y,gate,stasis,cyclic,patches_left\n0,1,1,0,0,0,2\n");
  const auto s = run_cli("render " + q("t.csv") + " --figure " + q("x.pdf"));
  EXPECT_EQ(s.status, 2) << s.output;
  EXPECT_NE(s.output.find("--figure"), std::string::npos) << s.output;
  const auto t = run_cli("render " + q("t.csv") + " --figure " + q("ok.png") + " --timeline " +
                         q("x.gif"));
  EXPECT_EQ(t.status, 2) << t.output;
  EXPECT_NE(t.output.find("--timeline"), std::string::npos) << t.output;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "ok.png"));  // refused before drawing anything
}

// A trace drawn in a scenario it was not recorded in is refused, saying what differs.
TEST_F(FiguresCli, RenderRefusesATraceOfAnotherScenario) {
  const auto r = run_cli("run --condition random --seed 3 --max-steps 500" + scenario() +
                         " --trace " + q("t.csv"));
  ASSERT_EQ(r.status, 0) << r.output;
  // The built-in scenario has four patches; the tiny one two.
  const auto paper = run_cli("render " + q("t.csv") + " --figure " + q("p.svg"));
  EXPECT_EQ(paper.status, 2) << paper.output;
  EXPECT_NE(paper.output.find("t.csv: step 0: patches_left is 2 at the start, the scenario has 4 "
                              "food patches: the trace does not fit the scenario built-in (paper)"),
            std::string::npos)
      << paper.output;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "p.svg"));
  // The tiny scenario with a barrier where the trace starts.
  const PathRecord trace = read_trace(dir_ / "t.csv", testing::tiny_scenario());
  Scenario other = testing::tiny_scenario();
  const Vec2 start{trace.samples[0].x, trace.samples[0].y};
  other.arena.barriers.push_back({{start.x - 0.5, start.y}, {start.x + 0.5, start.y}});
  write_file_atomically(dir_ / "other.toml", scenario_to_toml(other));
  const auto moved = run_cli("render " + q("t.csv") + " --figure " + q("o.svg") + " --scenario " +
                             q("other.toml"));
  EXPECT_EQ(moved.status, 2) << moved.output;
  EXPECT_NE(moved.output.find("t.csv: step 0: the body at ("), std::string::npos) << moved.output;
  EXPECT_NE(moved.output.find(") overlaps arena.barriers[1] (0 u from it, body radius 1)"),
            std::string::npos)
      << moved.output;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "o.svg"));
  // In its own scenario it draws.
  EXPECT_EQ(run_cli("render " + q("t.csv") + " --figure " + q("t.svg") + scenario()).status, 0);
}

TEST_F(FiguresCli, BadTraceIsExit2NamingFileAndLine) {
  write_file_atomically(dir_ / "bad.csv",
                        "step,x,y,gate,stasis,cyclic,patches_left\n0,1,1,0,0,0,2\n1,1,zz,0,0,0,2\n");
  const auto r = run_cli("render " + q("bad.csv") + " --figure " + q("out.png") + scenario());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find((dir_ / "bad.csv").string() + ":3: column 'y'"), std::string::npos)
      << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "out.png"));
  const auto m = run_cli("render " + q("missing.csv") + " --figure " + q("out.png"));
  EXPECT_EQ(m.status, 2) << m.output;
  EXPECT_NE(m.output.find("cannot open trace file"), std::string::npos) << m.output;
}

}  // namespace
}  // namespace unstuck::render
