#include "trace_columns.hpp"

#include "scenario_toml.hpp"

namespace unstuck {

namespace {

using W = ForagerModel::Wiring;
using S = ForagerState;

}  // namespace

const std::array<TraceColumn, kTraceColumns>& trace_columns() {
  // In TraceField's order.
  static const std::array<TraceColumn, kTraceColumns> columns = {{
      {"step", TraceKind::count, [](const S& s, const W&) { return static_cast<double>(s.step); }},
      {"x", TraceKind::real, [](const S& s, const W&) { return s.position.x; }},
      {"y", TraceKind::real, [](const S& s, const W&) { return s.position.y; }},
      {"heading", TraceKind::real, [](const S& s, const W&) { return s.heading; }},
      {"stasis", TraceKind::real, [](const S& s, const W&) { return s.stasis.level(); }},
      {"cyclic", TraceKind::real, [](const S& s, const W&) { return s.cycle.level(); }},
      {"gate", TraceKind::real, [](const S& s, const W&) { return s.gate; }},
      {"patches_left", TraceKind::count,
       [](const S& s, const W&) { return static_cast<double>(s.patches_left); }},
      {"taste", TraceKind::flag, [](const S& s, const W&) { return s.taste; }},
      {"lsi", TraceKind::real, [](const S& s, const W& w) { return s.network.rate[w.lsi]; }},
      {"rsi", TraceKind::real, [](const S& s, const W& w) { return s.network.rate[w.rsi]; }},
      {"ts", TraceKind::real, [](const S& s, const W& w) { return s.network.rate[w.ts]; }},
      {"lm", TraceKind::real, [](const S& s, const W& w) { return s.network.rate[w.lm]; }},
      {"rm", TraceKind::real, [](const S& s, const W& w) { return s.network.rate[w.rm]; }},
      {"chem_left", TraceKind::real, [](const S& s, const W&) { return s.chem_left; }},
      {"chem_right", TraceKind::real, [](const S& s, const W&) { return s.chem_right; }},
  }};
  return columns;
}

std::string trace_csv_header() {
  std::string out;
  for (const TraceColumn& c : trace_columns())
    out += (out.empty() ? "" : ",") + std::string(c.name);
  return out + "\n";
}

void write_trace_row(std::ostream& o, const ForagerState& s, const ForagerModel::Wiring& w) {
  bool first = true;
  for (const TraceColumn& c : trace_columns()) {
    if (!first) o << ',';
    first = false;
    const double v = c.value(s, w);
    switch (c.kind) {
      case TraceKind::count:
        o << static_cast<long long>(v);
        break;
      case TraceKind::real:
        o << format_double(v);
        break;
      case TraceKind::flag:
        o << v;  // 0 or 1, as the stream prints a double
        break;
    }
  }
  o << '\n';
}

}  // namespace unstuck
