// The per-step trace of one trial: its columns, in order, with what each holds. `unstuck run
// --trace` writes them as CSV, unstuck.run() returns them as numpy arrays, and the renderer's
// path record reads the same fields back (src/render/path_record.cpp). A new column is one row
// of trace_columns() (trace_columns.cpp).
#pragma once

#include <array>
#include <cstddef>
#include <ostream>
#include <string>

#include "unstuck/forager.hpp"

namespace unstuck {

/// A column of the trace, by position.
enum class TraceField : std::size_t {
  step,
  x,
  y,
  heading,
  stasis,
  cyclic,
  gate,
  patches_left,
  taste,
  lsi,
  rsi,
  ts,
  lm,
  rm,
  chem_left,
  chem_right,
};
inline constexpr std::size_t kTraceColumns = 16;

/// How a column's values are written in the CSV.
enum class TraceKind {
  count,  ///< a whole number (step, patches_left)
  real,   ///< a double, shortest round-trip text (format_double)
  flag,   ///< 0 or 1 (taste)
};

struct TraceColumn {
  const char* name;
  TraceKind kind;
  /// The column's value in state `s` of a model wired as `w`.
  double (*value)(const ForagerState& s, const ForagerModel::Wiring& w);
};

/// Every column, in the order of the CSV's header.
const std::array<TraceColumn, kTraceColumns>& trace_columns();

inline const TraceColumn& trace_column(TraceField f) {
  return trace_columns()[static_cast<std::size_t>(f)];
}
inline double trace_value(TraceField f, const ForagerState& s, const ForagerModel::Wiring& w) {
  return trace_column(f).value(s, w);
}

/// The CSV's header line, "step,x,...,chem_right\n".
std::string trace_csv_header();
/// One CSV row, for state `s`.
void write_trace_row(std::ostream& o, const ForagerState& s, const ForagerModel::Wiring& w);

}  // namespace unstuck
