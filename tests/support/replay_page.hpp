// Test helper: the data of a replay page (replay_html, `unstuck view`) read back: its JSON
// element and each trial's base64 columns decoded, as the page's script decodes them.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace unstuck::testing {

inline std::string base64_decode(const std::string& text) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::string out;
  int bits = 0, acc = 0;
  for (char c : text) {
    if (c == '=') break;
    const int v = value(c);
    if (v < 0) throw std::runtime_error("not base64");
    acc = (acc << 6) | v;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>((acc >> bits) & 0xFF);
    }
  }
  return out;
}

/// The JSON of the page's <script id="replay-data"> element.
inline nlohmann::json replay_data(const std::string& html) {
  const std::string open = "<script id=\"replay-data\" type=\"application/json\">";
  const std::size_t a = html.find(open);
  if (a == std::string::npos) throw std::runtime_error("no replay-data element");
  const std::size_t b = html.find("</script>", a);
  return nlohmann::json::parse(html.substr(a + open.size(), b - a - open.size()));
}

/// A trial's column decoded into values of type T (little-endian, as written).
template <class T>
std::vector<T> replay_column(const nlohmann::json& trial, const std::string& name) {
  const std::string bytes = base64_decode(trial.at(name).get<std::string>());
  std::vector<T> out(bytes.size() / sizeof(T));
  std::memcpy(out.data(), bytes.data(), out.size() * sizeof(T));
  return out;
}

/// The absolute steps of a trial's kept samples.
inline std::vector<long long> replay_steps(const nlohmann::json& trial) {
  const std::vector<std::uint32_t> d = replay_column<std::uint32_t>(trial, "dstep");
  std::vector<long long> steps;
  long long s = trial.at("first_step").get<long long>();
  for (std::uint32_t v : d) steps.push_back(s += v);
  return steps;
}

}  // namespace unstuck::testing
