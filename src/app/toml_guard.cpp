#include "toml_guard.hpp"

#include <cstdio>
#include <vector>

#include "unstuck/error.hpp"
#include "unstuck/limits.hpp"

namespace unstuck {

void guard_toml_text(std::string_view t, const std::string& source) {
  enum class State { normal, comment, basic, literal, multi_basic, multi_literal };
  State state = State::normal;
  long long line = 1, column = 1;
  auto fail = [&](const std::string& what) {
    throw InvalidInput(source + ":" + std::to_string(line) + ":" + std::to_string(column) +
                       ": TOML syntax error: " + what);
  };
  auto starts = [&](std::size_t i, std::string_view s) { return t.substr(i, s.size()) == s; };
  std::size_t i = starts(0, "\xEF\xBB\xBF") ? 3 : 0;  // a UTF-8 byte order mark is allowed
  // Moves past n bytes, keeping line and column.
  auto advance = [&](std::size_t n) {
    for (; n > 0 && i < t.size(); --n, ++i) {
      if (t[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
  };
  // After a backslash in a basic string toml++ tests the next characters for whitespace (a
  // line-ending backslash?), so a non-ASCII one there trips the bug too. No TOML escape starts
  // with a non-ASCII character, so refusing it refuses nothing valid.
  auto check_after_backslash = [&] {
    std::size_t j = i + 1;
    while (j < t.size() && (t[j] == ' ' || t[j] == '\t')) ++j;
    if (j < t.size() && static_cast<unsigned char>(t[j]) >= 0x80) {
      advance(j - i);
      fail("non-ASCII character after a backslash (not a TOML escape)");
    }
  };
  unsigned char last = '\n';  // last byte outside strings other than a space or tab
  // Nesting depth, counted before toml++ recurses into it: every part of a dotted key (in a
  // table header, a key line or an inline table) and every array or inline table opened. The
  // stack holds what is open ('h' a table header's brackets, 'a' an array, 't' an inline table)
  // and the key parts counted before it opened.
  struct Open {
    char kind;
    int dots;
  };
  std::vector<Open> open;
  bool in_key = true;    // at a key (the start of a line, in a header, after '{' or ',' in one)
  int key_dots = 0;      // parts of the key being read, less one
  int outer_dots = 0;    // key parts of the arrays and inline tables open around it
  int header_depth = 0;  // tables the last [header] opened
  const auto check_depth = [&] {
    const long long depth = static_cast<long long>(header_depth) + outer_dots + key_dots +
                            static_cast<long long>(open.size()) + 1;
    if (depth > limits::kMaxTomlNesting)
      fail("nested deeper than " + std::to_string(limits::kMaxTomlNesting) +
           " levels (tables in tables, by dotted keys, headers or inline tables, and arrays in "
           "arrays): expected at most " +
           std::to_string(limits::kMaxTomlNesting));
  };
  const auto at_newline = [&] {
    if (open.empty() || open.back().kind == 'h') {
      open.clear();
      in_key = true;
      key_dots = 0;
      outer_dots = 0;
    }
  };
  const auto track_nesting = [&](unsigned char c) {
    switch (c) {
      case '\n':
        at_newline();
        break;
      case '.':
        if (in_key) {
          ++key_dots;
          check_depth();
        }
        break;
      case '=':
        in_key = false;
        break;
      case '[':
      case '{': {
        const bool header = c == '[' && in_key && (open.empty() || open.back().kind == 'h');
        if (header && open.empty()) header_depth = 0;
        open.push_back({header ? 'h' : c == '[' ? 'a' : 't', key_dots});
        outer_dots += key_dots;
        key_dots = 0;
        in_key = header || c == '{';
        check_depth();
        break;
      }
      case ']':
      case '}':
        if (!open.empty()) {
          const Open o = open.back();
          open.pop_back();
          outer_dots -= o.dots;
          if (o.kind == 'h') {
            if (open.empty()) {  // the end of the header: its table is key_dots + 1 deep
              header_depth = key_dots + 1;
              key_dots = 0;
            }
          } else {
            key_dots = 0;
            in_key = false;
          }
        }
        break;
      case ',':
        if (!open.empty() && open.back().kind == 't') {
          in_key = true;
          key_dots = 0;
        }
        break;
      default:
        break;
    }
  };
  while (i < t.size()) {
    const unsigned char c = static_cast<unsigned char>(t[i]);
    // The buggy function misbehaves only for code points in two blocks; toml++ also scans bare
    // values up to their end (across quotes and brackets), so the only place this scan can be
    // sure such a character never reaches it is a comment. Refuse them everywhere else.
    if (c >= 0xC2 && c <= 0xEF && state != State::comment && state != State::normal &&
        i + 1 < t.size()) {
      const auto c1 = static_cast<unsigned char>(t[i + 1]);
      const auto c2 = i + 2 < t.size() ? static_cast<unsigned char>(t[i + 2]) : 0u;
      const unsigned cp = c < 0xE0 ? ((c & 0x1Fu) << 6) | (c1 & 0x3Fu)
                                   : ((c & 0x0Fu) << 12) | ((c1 & 0x3Fu) << 6) | (c2 & 0x3Fu);
      if ((cp >= 0xA1 && cp <= 0x499) || (cp >= 0xFB26 && cp <= 0xFEFE)) {
        char code[16];
        std::snprintf(code, sizeof code, "U+%04X", cp);
        fail(std::string("character ") + code +
             " is only allowed in comments (U+00A1-U+0499 and U+FB26-U+FEFE trip a bug of the "
             "TOML parser, toml++ 3.3)");
      }
    }
    switch (state) {
      case State::normal:
        if (c >= 0x80) fail("non-ASCII character outside a string or comment");
        // A string starts only where a key or a value may: at the start of a line, after '=',
        // '.', '[', '{' or ','. Anywhere else a quote is a syntax error, and refusing it keeps
        // this scan in step with toml++ (found by fuzzing: d=0"""x...).
        if ((c == '"' || c == '\'') && last != '\n' && last != '\r' && last != '=' &&
            last != '.' && last != '[' && last != '{' && last != ',')
          fail(std::string("unexpected ") + (c == '"' ? "'\"'" : "\"'\"") +
               " (a string starts a key or a value only)");
        if (c != ' ' && c != '\t') last = c;
        track_nesting(c);
        if (c == '#') {
          state = State::comment;
        } else if (starts(i, "\"\"\"")) {
          state = State::multi_basic;
          advance(2);
        } else if (starts(i, "'''")) {
          state = State::multi_literal;
          advance(2);
        } else if (c == '"') {
          state = State::basic;
        } else if (c == '\'') {
          state = State::literal;
        }
        advance(1);
        break;
      case State::comment:
        if (c == '\n') {
          state = State::normal;
          last = '\n';
          at_newline();
        }
        advance(1);
        break;
      case State::basic:
        if (c == '\\') {
          check_after_backslash();
          advance(2);  // an escape: the next byte is never the closing quote
          break;
        }
        if (c == '"' || c == '\n') state = State::normal;
        advance(1);
        break;
      case State::literal:
        if (c == '\'' || c == '\n') state = State::normal;
        advance(1);
        break;
      case State::multi_basic:
        if (c == '\\') {
          check_after_backslash();
          std::size_t j = i + 1;
          while (j < t.size() && (t[j] == ' ' || t[j] == '\t')) ++j;
          if (j < t.size() && (t[j] == '\n' || t[j] == '\r')) {
            // Line-ending backslash: whitespace and newlines up to the next text are trimmed.
            while (j < t.size() && (t[j] == ' ' || t[j] == '\t' || t[j] == '\n' || t[j] == '\r'))
              ++j;
            advance(j - i);
            if (i < t.size() && static_cast<unsigned char>(t[i]) >= 0x80)
              fail("a non-ASCII character right after a line-ending backslash is not supported "
                   "(it trips a bug of the TOML parser, toml++ 3.3)");
            break;
          }
          advance(2);
          break;
        }
        if (starts(i, "\"\"\"")) {
          state = State::normal;
          std::size_t n = 3;
          while (n < 5 && i + n < t.size() && t[i + n] == '"') ++n;  // """"" ends with quotes
          advance(n);
          break;
        }
        advance(1);
        break;
      case State::multi_literal:
        if (starts(i, "'''")) {
          state = State::normal;
          std::size_t n = 3;
          while (n < 5 && i + n < t.size() && t[i + n] == '\'') ++n;
          advance(n);
          break;
        }
        advance(1);
        break;
    }
  }
}

}  // namespace unstuck
