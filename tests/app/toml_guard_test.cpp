// The guard in front of toml++ and the names' escaping: both found by fuzzing the scenario
// loader (docs/robustness.md).
#include "toml_guard.hpp"

#include <gtest/gtest.h>

#include "robust_scenarios.hpp"
#include "scenario_toml.hpp"
#include "unstuck/error.hpp"

namespace unstuck {
namespace {

std::string guard_error(const std::string& text) {
  try {
    guard_toml_text(text, "g.toml");
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

TEST(TomlGuard, NonAsciiOutsideStringsAndCommentsIsASyntaxError) {
  // The fuzzer's input: U+035E after a bare key, which sent toml++ 3.3 into unreachable code.
  EXPECT_EQ(guard_error("nte\xcd\x9e,!A"),
            "g.toml:1:4: TOML syntax error: non-ASCII character outside a string or comment");
  EXPECT_EQ(guard_error("dt = 0.1\n[body]\nradius = 2\xc3\xa9\n").rfind("g.toml:3:11:", 0), 0u);
  // The fuzzer's second input: a backslash then U+FEC5 in a multi-line string (toml++ looks for
  // a line-ending backslash's whitespace); and the same in single-line strings, after spaces.
  EXPECT_EQ(guard_error("[\"\"\"ta\\\xef\xbb\x85\x1c\\\\\\\\"),
            "g.toml:1:8: TOML syntax error: non-ASCII character after a backslash (not a TOML "
            "escape)");
  EXPECT_EQ(guard_error("a = \"x\\  \xc3\xa9\"\n").rfind("g.toml:1:10: TOML syntax error: "
                                                          "non-ASCII character after a backslash",
                                                          0),
            0u)
      << guard_error("a = \"x\\  \xc3\xa9\"\n");
  // The fuzzer's third input: quotes where no string may start, which toml++ does not read as a
  // string (so the non-ASCII character after them is outside one).
  EXPECT_EQ(guard_error("d=0\"\"\"x\xca\xa2"),
            "g.toml:1:4: TOML syntax error: unexpected '\"' (a string starts a key or a value "
            "only)");
  EXPECT_NE(guard_error("a = \"x\"'y'\n").find("1:8: TOML syntax error: unexpected \"'\""),
            std::string::npos)
      << guard_error("a = \"x\"'y'\n");
  // The multi-line string case of toml++'s #190.
  EXPECT_NE(guard_error("s = \"\"\"\\\n  \xc2\xa7\"\"\"\n").find("g.toml:2:3: TOML syntax error: "
                                                               "a non-ASCII character right after "
                                                               "a line-ending backslash"),
            std::string::npos);
}

TEST(TomlGuard, NonAsciiInsideStringsAndCommentsIsLeftAlone) {
  for (const char* text : {
           "# caf\xc3\xa9\ndt = 0.1\n",
           "\xEF\xBB\xBF" "dt = 0.1\n",  // byte order mark
           "a = \"\xe2\x86\x92\"\n",
           "a = '\xe2\x86\x92'\n",
           "a = \"\\\"\xe2\x86\x92\"\n",  // escaped quote inside
           "a = \"\"\"\n\xe2\x86\x92\n\"\"\"\n",
           "a = \"\"\"x\"\"\"\"\"\n# \xe2\x86\x92\n",  // closing quotes plus two more
           "a = '''\n\xe2\x86\x92'''\n",
           "\"k\" = 1\n[\"t\"]\n[[ 'u' ]]\nv.\"w\" = { x = \"\xe2\x86\x92\", 'y' = [ \"a\",\n # c\n 'b' ] }\n",
           "a = \"\"\"\\\n  x\xe2\x86\x92\"\"\"\n",
       }) {
    EXPECT_EQ(guard_error(text), "") << text;
  }
  // The two blocks that trip toml++ are refused in strings (names), and allowed in comments.
  EXPECT_EQ(guard_error("a = \"\xce\xa9\"\n"),
            "g.toml:1:6: TOML syntax error: character U+03A9 is only allowed in comments "
            "(U+00A1-U+0499 and U+FB26-U+FEFE trip a bug of the TOML parser, toml++ 3.3)");
  EXPECT_NE(guard_error("a = '''x\n\xef\xb3\xbf'''\n").find("character U+FCFF"), std::string::npos);
  EXPECT_EQ(guard_error("# \xce\xa9 \xef\xb3\xbf\na = 1\n"), "");
  // And through the loader: a non-ASCII comment in a real scenario.
  const std::string toml = "# r\xc3\xa9glage\n" + scenario_to_toml(testing::robust_scenario());
  EXPECT_EQ(scenario_from_toml(toml, "s.toml"), testing::robust_scenario());
}

TEST(ScenarioTomlNames, ControlCharactersInNamesRoundTrip) {
  Scenario s = testing::robust_scenario();
  s.network.neurons.push_back({"odd\nname\t\x7f\"\\", 1.0, 0.0, 0.0});
  s.network.synapses.push_back({"odd\nname\t\x7f\"\\", "LM", 0.5, false});
  const std::string toml = scenario_to_toml(s);
  EXPECT_NE(toml.find("\"odd\\u000Aname\\u0009\\u007F\\\"\\\\\""), std::string::npos) << toml;
  EXPECT_EQ(scenario_from_toml(toml, "names.toml"), s);
}

TEST(ScenarioTomlNames, NonAsciiNamesAreWrittenAsEscapes) {
  // The fuzzer's fourth input loaded a name "\u014F" (an escape, so the guard let it pass) and
  // wrote it raw, which the guard then refused: names are now written in ASCII.
  Scenario s = testing::robust_scenario();
  s.network.neurons.push_back({"\xc5\x8f-\xe2\x86\x92-\xf0\x9f\x90\x9c", 1.0, 0.0, 0.0});
  const std::string toml = scenario_to_toml(s);
  EXPECT_NE(toml.find("\"\\u014F-\\u2192-\\U0001F41C\""), std::string::npos) << toml;
  EXPECT_EQ(scenario_from_toml(toml, "names.toml"), s);
}

}  // namespace
}  // namespace unstuck
