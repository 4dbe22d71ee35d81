#include "csv.hpp"

#include <charconv>
#include <cmath>

#include "unstuck/error.hpp"

namespace unstuck {

namespace {

std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\t')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t' || s[b - 1] == '\r')) --b;
  return s.substr(a, b - a);
}

}  // namespace

bool CsvReader::next(std::vector<std::string>& cells) {
  cells.clear();
  while (std::getline(in_, buffer_)) {
    ++line_;
    // A UTF-8 byte order mark (as spreadsheets write) is not part of the first cell.
    if (line_ == 1 && buffer_.rfind("\xEF\xBB\xBF", 0) == 0) buffer_.erase(0, 3);
    // A CRLF line end is not part of the last cell, quoted or not.
    if (!buffer_.empty() && buffer_.back() == '\r') buffer_.pop_back();
    // Lines ended by CR alone (classic Mac OS) read as one line: say so, rather than what the
    // cells of that one line look like.
    if (buffer_.find('\r') != std::string::npos && buffer_.find('"') == std::string::npos)
      throw InvalidInput(source_ + ":" + std::to_string(line_) +
                         ": lines end in a carriage return alone (CR, classic Mac OS): expected "
                         "LF or CRLF line ends");
    if (trim(buffer_).empty()) continue;
    std::string cell;
    bool quoted = false, was_quoted = false;
    for (std::size_t i = 0; i < buffer_.size(); ++i) {
      const char c = buffer_[i];
      if (quoted) {
        if (c == '"' && i + 1 < buffer_.size() && buffer_[i + 1] == '"') {
          cell += '"';
          ++i;
        } else if (c == '"') {
          quoted = false;
        } else {
          cell += c;
        }
      } else if (c == '"' && trim(cell).empty()) {
        quoted = was_quoted = true;
        cell.clear();
      } else if (c == ',') {
        cells.push_back(was_quoted ? cell : trim(cell));
        cell.clear();
        was_quoted = false;
      } else {
        cell += c;
      }
    }
    if (quoted) {
      throw InvalidInput(source_ + ":" + std::to_string(line_) +
                         ": unterminated quoted field (quoted fields may not span lines)");
    }
    cells.push_back(was_quoted ? cell : trim(cell));
    return true;
  }
  return false;
}

std::optional<double> parse_finite(const std::string& cell) {
  if (cell.empty()) return std::nullopt;
  const char* begin = cell.data();
  const char* end = begin + cell.size();
  if (*begin == '+') {
    ++begin;
    if (begin == end || *begin == '-') return std::nullopt;  // "+-1" is not a number
  }
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end || !std::isfinite(value)) return std::nullopt;
  return value;
}

std::string printable(std::string_view text, std::size_t max_chars) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (i == max_chars) {
      out += "...";
      break;
    }
    const auto u = static_cast<unsigned char>(text[i]);
    if (u < 0x20 || u == 0x7f) {
      static const char hex[] = "0123456789abcdef";
      out += "\\x";
      out += hex[u >> 4];
      out += hex[u & 15];
    } else if (u == '\\') {
      out += "\\\\";
    } else {
      out += text[i];
    }
  }
  return out;
}

}  // namespace unstuck
