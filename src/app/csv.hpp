// A streaming CSV reader: one row in memory at a time, so a log of any length reads in
// constant memory. Fields are separated by commas; surrounding spaces are trimmed; a field
// may be double-quoted ("" inside quotes is a quote).
#pragma once

#include <istream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace unstuck {

class CsvReader {
 public:
  CsvReader(std::istream& in, std::string source) : in_(in), source_(std::move(source)) {}

  /// Reads the next non-blank row into cells; false at end of input. Throws InvalidInput on an
  /// unterminated quote.
  bool next(std::vector<std::string>& cells);

  /// 1-based line number of the row last read.
  long long line() const { return line_; }
  const std::string& source() const { return source_; }

 private:
  std::istream& in_;
  std::string source_;
  std::string buffer_;
  long long line_ = 0;
};

/// Parses a whole cell as a finite double; nullopt if it is not one.
std::optional<double> parse_finite(const std::string& cell);

/// A cell or name as quoted in a message: control characters (a NUL byte would cut the message
/// short) written as \xNN, a backslash as \\, and text beyond `max_chars` bytes left out ("...").
std::string printable(std::string_view text, std::size_t max_chars = 80);

}  // namespace unstuck
