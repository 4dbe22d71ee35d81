// Included first (em++ -include) in the WebAssembly build of the core (scripts/wasm-check.sh,
// docs/viewer.md): what Debian 12's Emscripten 3.1.6 (Clang 14, its libc++) lacks of C++20 that
// the core uses. Not used by any other build.
#pragma once

#include <bit>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <type_traits>

#ifndef __cpp_lib_bit_cast
namespace std {
// std::bit_cast as Clang's builtin, which that Clang has.
template <class To, class From>
constexpr To bit_cast(const From& from) noexcept {
  return __builtin_bit_cast(To, from);
}
}  // namespace std
#endif

#if defined(_LIBCPP_VERSION) && _LIBCPP_VERSION < 16000
namespace std {
// That libc++ has no floating-point to_chars (a double converts to the deleted bool overload).
// The module writes doubles only into error messages and the scenario's JSON (json_text.hpp):
// "%.17g", which reads back as the same double (not always the shortest such text, as the
// native build's is).
inline to_chars_result to_chars(char* first, char* last, double value) {
  char text[32];
  const int n = std::snprintf(text, sizeof text, "%.17g", value);
  if (n < 0 || n > last - first) return {last, errc::value_too_large};
  std::memcpy(first, text, static_cast<size_t>(n));
  return {first + n, errc{}};
}
}  // namespace std
#endif
