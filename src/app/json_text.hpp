// JSON written as text where a page's script reads it: the replay pages' data (src/render) and
// the live page's module (src/wasm), which share how a scenario's arena is drawn. Header-only,
// so that the WebAssembly module needs no library beyond the core.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>

#include "unstuck/forager.hpp"

namespace unstuck {

/// A string as JSON text: quotes, backslashes and control characters escaped, and "</" as
/// "<\/", so that it cannot close the script element it sits in.
inline std::string json_string(std::string_view text) {
  std::string out = "\"";
  char prev = 0;
  for (char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '/' && prev == '<') {
      out += "\\/";
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += c;
    }
    prev = c;
  }
  return out + "\"";
}

/// A number as JSON text that reads back as the same double; null if it is not finite.
inline std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

/// The members of a JSON object (no braces) that draw `sc`'s arena and its agent: width, height,
/// dt, w_max, body_radius, sensor_angle, barriers ([x0, y0, x1, y1] each), patches ([x, y,
/// size, radius], with a fifth element, 1, for a decoy) and start_region ([x0, y0, x1, y1]).
inline std::string scenario_drawing_json(const Scenario& sc) {
  std::string o = "\"width\":" + json_number(sc.arena.width) +
                  ",\"height\":" + json_number(sc.arena.height) + ",\"dt\":" + json_number(sc.dt);
  o += ",\"w_max\":" + json_number(sc.detectors.gate.w_max);
  o += ",\"body_radius\":" + json_number(sc.body.radius);
  o += ",\"sensor_angle\":" + json_number(sc.body.sensor_angle);
  o += ",\"barriers\":[";
  for (std::size_t i = 0; i < sc.arena.barriers.size(); ++i) {
    const Segment& b = sc.arena.barriers[i];
    o += (i ? "," : "") + std::string("[") + json_number(b.a.x) + "," + json_number(b.a.y) + "," +
         json_number(b.b.x) + "," + json_number(b.b.y) + "]";
  }
  o += "],\"patches\":[";
  for (std::size_t i = 0; i < sc.arena.patches.size(); ++i) {
    const PatchDef& p = sc.arena.patches[i];
    o += (i ? "," : "") + std::string("[") + json_number(p.center.x) + "," +
         json_number(p.center.y) + "," + json_number(p.size) + "," +
         json_number(sc.food.radius_per_sqrt_size * std::sqrt(p.size)) + (p.decoy ? ",1]" : "]");
  }
  const Rect& r = sc.arena.start_region;
  o += "],\"start_region\":[" + json_number(r.x0) + "," + json_number(r.y0) + "," +
       json_number(r.x1) + "," + json_number(r.y1) + "]";
  return o;
}

}  // namespace unstuck
