// A guard in front of toml++ 3.3 (Debian 12): its parser reaches __builtin_unreachable() (undefined
// behaviour) on some non-ASCII characters where it looks for whitespace (found by fuzzing; upstream
// marzer/tomlplusplus issues #190 and #295). TOML allows non-ASCII text only inside strings and
// comments, so a non-ASCII byte anywhere else is refused here, as the syntax error it is, before
// toml++ sees it.
#pragma once

#include <string>
#include <string_view>

namespace unstuck {

/// Throws InvalidInput "source:line:column: TOML syntax error: ..." for: a code point of
/// U+00A1-U+0499 or U+FB26-U+FEFE (the ones that trip toml++) anywhere but in a comment; any
/// other non-ASCII byte outside strings and comments; a non-ASCII character after a backslash in
/// a string, or after a multi-line string's line-ending backslash (toml++ #190); a quote where no
/// string may start. Anything else is left for toml++ to judge.
void guard_toml_text(std::string_view text, const std::string& source);

}  // namespace unstuck
