// A guard in front of toml++ 3.3 (Debian 12): its parser reaches __builtin_unreachable() (undefined
// behaviour) on some non-ASCII characters where it looks for whitespace (found by fuzzing; upstream
// marzer/tomlplusplus issues #190 and #295). TOML allows non-ASCII text only inside strings and
// comments, so a non-ASCII byte anywhere else is refused here, as the syntax error it is, before
// toml++ sees it.
#pragma once

#include <string>
#include <string_view>

namespace unstuck {

/// Throws InvalidInput "source:line:column: TOML syntax error: ..." for a non-ASCII byte outside
/// strings and comments, and for one that starts the text after a multi-line string's
/// line-ending backslash (issue #190). Anything else is left for toml++ to judge.
void guard_toml_text(std::string_view text, const std::string& source);

}  // namespace unstuck
