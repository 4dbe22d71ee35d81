// report.html: its pieces (base64, escaping, tables), and the page `unstuck reproduce` writes
// loaded in headless Chromium: no page error, every image decodes, a screenshot is drawn.
#include "report.hpp"

#include <gtest/gtest.h>

#include <regex>

#include "atomic_file.hpp"
#include "chromium_check.hpp"
#include "condition_names.hpp"
#include "render_fixtures.hpp"
#include "results_json.hpp"
#include "scenario_toml.hpp"

namespace unstuck::render {
namespace {

using unstuck::testing::Check;
using unstuck::testing::check_page;
using unstuck::testing::Chromium;
using unstuck::testing::chromium_binary;
using unstuck::testing::kChecker;
using testing::TempDir;

TEST(Base64, MatchesRfc4648TestVectors) {
  EXPECT_EQ(base64(""), "");
  EXPECT_EQ(base64("f"), "Zg==");
  EXPECT_EQ(base64("fo"), "Zm8=");
  EXPECT_EQ(base64("foo"), "Zm9v");
  EXPECT_EQ(base64("foob"), "Zm9vYg==");
  EXPECT_EQ(base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(base64(std::string("\xff\x00\x10", 3)), "/wAQ");
}

TEST(HtmlEscape, EscapesMarkup) {
  EXPECT_EQ(html_escape("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&#39;");
}

TEST(ReportHtml, HasTable1BesideThePaperTheTestsAndEveryFigure) {
  ExperimentResult r;
  r.config.seed = 77;
  r.config.trials = 2;
  r.config.max_steps = 1000;
  for (const char* name : {"random", "stasis+cyclic"}) {
    ConditionResult cr;
    cr.condition = unstuck::testing::condition(name);
    for (long long steps : {400LL, 600LL}) cr.runs.push_back({1, true, steps, 4, Failure::none, -1});
    r.conditions.push_back(cr);
  }
  summarize_experiment(r);
  ReportInputs in;
  in.command = "unstuck reproduce --seed 77 <x>";
  in.scenario = "built-in (paper)";
  in.figures.push_back({"arena", "The arena", "A caption & more", "PNGDATA", 720, {}, {}});
  const std::string html = report_html(r, in);
  EXPECT_NE(html.find("unstuck reproduce --seed 77 &lt;x&gt;"), std::string::npos);
  EXPECT_NE(html.find("<td class=\"name\">random</td><td>2 / 2</td><td>500</td>"),
            std::string::npos);
  // The paper's numbers for the same row.
  EXPECT_NE(html.find("<td>100 / 100</td><td>25,868</td><td>12,999</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>100 / 100</td><td>15,438</td><td>8,587</td>"), std::string::npos);
  // One comparison row: random vs stasis+cyclic, equal means, so t = 0 and not significant.
  EXPECT_NE(html.find("<td>0.000</td>"), std::string::npos);
  EXPECT_NE(html.find("not significant"), std::string::npos);
  EXPECT_NE(html.find("src=\"data:image/png;base64," + base64("PNGDATA") + "\""),
            std::string::npos);
  EXPECT_NE(html.find("A caption &amp; more"), std::string::npos);
  EXPECT_EQ(html.find("http://"), std::string::npos);  // opens offline
  EXPECT_EQ(html.find("https://"), std::string::npos);
  // How to re-run one trial; with shared starts, that needs --starts shared.
  EXPECT_NE(html.find("run --condition NAME --seed 77 --trial K</code>"), std::string::npos);
  r.config.starts = Starts::shared;
  EXPECT_NE(report_html(r, in).find("--seed 77 --trial K --starts shared</code>"),
            std::string::npos);
}

TEST(ReportInChromium, LoadsWithoutErrorsAndEveryFigureDecodes) {
  const std::string binary = chromium_binary();
  if (binary.empty()) {
    if (std::getenv("UNSTUCK_REQUIRE_CHROMIUM"))
      FAIL() << "UNSTUCK_REQUIRE_CHROMIUM is set but no chromium is installed";
    GTEST_SKIP() << "chromium is not installed (scripts/test.sh installs it)";
  }
  const Chromium chrome{binary};
  TempDir dir;
  write_file_atomically(dir / "tiny.toml", scenario_to_toml(testing::tiny_scenario()));
  const auto cli = testing::run_cli("reproduce --trials 2 --max-steps 3000 --threads 2 --seed 9 --scenario '" +
                                    (dir / "tiny.toml").string() + "' --out '" +
                                    (dir / "out").string() + "'");
  ASSERT_EQ(cli.status, 0) << cli.output;
  const std::string html = testing::read_bytes(dir / "out" / "report.html");
  ASSERT_NE(html.find("<head>"), std::string::npos);
  EXPECT_NE(html.find("<dt>Experiment seed</dt><dd>9</dd>"), std::string::npos)
      << "the report names the seed";
  EXPECT_NE(html.find("--seed 9"), std::string::npos) << "the report names the command";

  std::string checked = html;
  checked.insert(checked.find("<head>") + 6, kChecker);
  write_file_atomically(dir / "checked.html", checked);
  const Check ok = check_page(chrome, dir / "checked.html", dir / "profile1");
  int pngs = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir / "out" / "figures"))
    pngs += e.path().extension() == ".png";
  EXPECT_GE(pngs, 8);
  EXPECT_EQ(ok.images, pngs);
  EXPECT_EQ(ok.broken, 0);
  EXPECT_EQ(ok.errors, 0);

  // The check can fail: a corrupted image and a script error are both caught.
  std::string bad = checked;
  const std::size_t at = bad.find("base64,iVBOR");
  ASSERT_NE(at, std::string::npos);
  bad.replace(at + 7, 5, "AAAAA");
  bad.insert(bad.find("</body>"), "<script>undefined_function();</script>");
  write_file_atomically(dir / "bad.html", bad);
  const Check b = check_page(chrome, dir / "bad.html", dir / "profile2");
  EXPECT_EQ(b.broken, 1);
  EXPECT_GE(b.errors, 2);

  // A screenshot of the page is a real, non-blank image.
  const auto shot = dir / "shot.png";
  chrome.run("--window-size=1200,2400 --screenshot='" + shot.string() + "' 'file://" +
                 (dir / "out" / "report.html").string() + "'",
             dir / "profile3");
  ASSERT_TRUE(std::filesystem::exists(shot)) << "chromium wrote no screenshot";
  const auto [w, h] = testing::png_size(testing::read_bytes(shot));
  EXPECT_EQ(w, 1200u);
  EXPECT_EQ(h, 2400u);
  const testing::Ink ink = testing::ink_of_png(shot);
  EXPECT_GT(ink.non_white, 0.05);
  EXPECT_GE(ink.colours, 8u);
}

}  // namespace
}  // namespace unstuck::render
