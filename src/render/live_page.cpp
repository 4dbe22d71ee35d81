#include "live_page.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string_view>

#include "arena_figure.hpp"
#include "live_player.hpp"
#include "path_record.hpp"
#include "report.hpp"

namespace unstuck::render {

namespace {

std::string json_text(std::string_view text) {
  std::string o = "\"";
  for (const char c : text) {
    switch (c) {
      case '"':
        o += "\\\"";
        break;
      case '\\':
        o += "\\\\";
        break;
      case '\n':
        o += "\\n";
        break;
      case '\r':
        o += "\\r";
        break;
      case '\t':
        o += "\\t";
        break;
      case '<':
        o += "\\u003c";
        break;  // no "</script>" inside the data element
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          static const char* hex = "0123456789abcdef";
          o += "\\u00";
          o += hex[(c >> 4) & 0xF];
          o += hex[c & 0xF];
        } else {
          o += c;
        }
    }
  }
  return o + "\"";
}

std::string css(Rgb c) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "\"rgb(%d,%d,%d)\"", static_cast<int>(std::lround(c.r * 255)),
                static_cast<int>(std::lround(c.g * 255)), static_cast<int>(std::lround(c.b * 255)));
  return buf;
}

}  // namespace

std::string live_html(const LivePage& page, const char* module_js) {
  const std::string_view js = module_js == nullptr ? std::string_view() : module_js;
  if (js.empty()) throw std::invalid_argument("live_html: no WebAssembly module");
  if (js.find("</script") != std::string_view::npos || js.find("<!--") != std::string_view::npos)
    throw std::invalid_argument("live_html: the module's text would end its script element");
  std::string data = "{\"title\":" + json_text(page.title) +
                     ",\"command\":" + json_text(page.command) +
                     ",\"scenario_toml\":" + json_text(page.scenario_toml) +
                     ",\"scenario_label\":" + json_text(page.scenario_label) +
                     ",\"scenario_flag\":" + json_text(page.scenario_flag) + ",\"settings\":[";
  for (std::size_t i = 0; i < page.settings.size(); ++i)
    data += (i ? "," : "") + json_text(page.settings[i]);
  data += "],\"condition\":" + json_text(page.condition) + ",\"seed\":" + json_text(page.seed) +
          ",\"trial\":" + std::to_string(page.trial) +
          ",\"shared\":" + (page.shared ? "true" : "false") +
          ",\"max_steps\":" + std::to_string(page.max_steps);
  // The path figures' colours and thresholds (arena_figure.hpp, path_record.hpp), as the replay.
  data += ",\"colours\":{\"chemotaxis\":" + css(kChemotaxisColour) +
          ",\"weak\":" + css(kWeakInjectionColour) + ",\"strong\":" + css(kStrongInjectionColour) +
          ",\"patch\":" + css(kPatchColour) + ",\"barrier\":" + css(kBarrierColour) + "}";
  char thresholds[64];
  std::snprintf(thresholds, sizeof thresholds, ",\"weak_from\":%.17g,\"strong_from\":%.17g}",
                kWeakInjectionFrom, kStrongInjectionFrom);
  data += thresholds;
  std::string html;
  html.reserve(js.size() + data.size() + 64 * 1024);
  html += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  html += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  html += "<title>" + html_escape(page.title) + "</title>\n<style>\n";
  html += live_player_style();
  html += "</style>\n</head>\n<body>\n";
  html += "<h1>" + html_escape(page.title) + "</h1>\n";
  html += "<div id=\"live\" data-ready=\"\"></div>\n";
  html +=
      "<noscript><p>This page runs the simulation in JavaScript and WebAssembly (inline; "
      "nothing is fetched).</p></noscript>\n";
  html += "<script id=\"live-data\" type=\"application/json\">" + data + "</script>\n";
  html += "<script>\n";
  html.append(js);
  html += "\n</script>\n<script>\n";
  html += live_player_script();
  html += "</script>\n</body>\n</html>\n";
  return html;
}

}  // namespace unstuck::render
