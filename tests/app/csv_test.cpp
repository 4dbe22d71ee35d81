// The streaming CSV reader and the strict number parser behind `unstuck detect`.
#include "csv.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "unstuck/error.hpp"

namespace unstuck {
namespace {

using Rows = std::vector<std::vector<std::string>>;

Rows read_all(const std::string& text, std::vector<long long>* lines = nullptr) {
  std::istringstream in(text);
  CsvReader csv(in, "test.csv");
  Rows rows;
  std::vector<std::string> cells;
  while (csv.next(cells)) {
    rows.push_back(cells);
    if (lines != nullptr) lines->push_back(csv.line());
  }
  return rows;
}

TEST(Csv, SplitsTrimsAndCountsLines) {
  std::vector<long long> lines;
  const Rows rows = read_all("a, b ,c\n\n  \n1,2,3\n4,,\n", &lines);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(rows[1], (std::vector<std::string>{"1", "2", "3"}));
  EXPECT_EQ(rows[2], (std::vector<std::string>{"4", "", ""}));  // trailing empty cells kept
  EXPECT_EQ(lines, (std::vector<long long>{1, 4, 5}));            // blank lines skipped, counted
}

TEST(Csv, QuotedFields) {
  const Rows rows = read_all("\"a,b\",\"say \"\"hi\"\"\", \"  padded  \"\n");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"a,b", "say \"hi\"", "  padded  "}));
}

TEST(Csv, UnterminatedQuoteNamesTheLine) {
  std::istringstream in("a,b\n1,\"oops\n");
  CsvReader csv(in, "log.csv");
  std::vector<std::string> cells;
  ASSERT_TRUE(csv.next(cells));
  try {
    csv.next(cells);
    FAIL() << "no error";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(std::string(e.what()).rfind("log.csv:2:", 0), 0u) << e.what();
  }
}

TEST(Csv, WindowsLineEndsAreNotPartOfCells) {
  const Rows rows = read_all("step,\"reward\"\r\n0,\"1\"\r\n");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"step", "reward"}));
  EXPECT_EQ(rows[1], (std::vector<std::string>{"0", "1"}));
}

TEST(Csv, ByteOrderMarkIsDropped) {
  const Rows rows = read_all("\xEF\xBB\xBFstep,a\n0,1\n");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0][0], "step");
  // Only at the start of the file.
  const Rows later = read_all("a\n\xEF\xBB\xBFx\n");
  EXPECT_EQ(later[1][0], "\xEF\xBB\xBFx");
}

TEST(Csv, ParseFiniteAcceptsNumbersOnly) {
  EXPECT_EQ(parse_finite("1"), 1.0);
  EXPECT_EQ(parse_finite("-2.5"), -2.5);
  EXPECT_EQ(parse_finite("+3"), 3.0);
  EXPECT_EQ(parse_finite("1e-3"), 1e-3);
  EXPECT_EQ(parse_finite("0.1"), 0.1);
  EXPECT_EQ(parse_finite("-0"), -0.0);
  EXPECT_EQ(parse_finite("4.9406564584124654e-324"), 4.9406564584124654e-324);
  for (const char* bad : {"", " ", "abc", "1x", "1,5", "0x10", "nan", "inf", "-inf", "1e400",
                          "--1", "+-1", "-+1", "++1", "+", "-", "1 2"}) {
    EXPECT_FALSE(parse_finite(bad)) << "'" << bad << "'";
  }
}

}  // namespace
}  // namespace unstuck
