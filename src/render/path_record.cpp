#include "path_record.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <optional>

#include "csv.hpp"
#include "input_file.hpp"
#include "trace_columns.hpp"
#include "scenario_toml.hpp"
#include "unstuck/error.hpp"

namespace unstuck::render {

Driver driver_of(double gate, double w_max) {
  const double f = w_max > 0 ? gate / w_max : (gate > 0 ? 1.0 : 0.0);
  if (f >= kStrongInjectionFrom) return Driver::strong_injection;
  if (f >= kWeakInjectionFrom) return Driver::weak_injection;
  return Driver::chemotaxis;
}

PathRecorder::PathRecorder(const ForagerModel& model, const ForagerState& start)
    : wiring_(model.wiring()) {
  record_.first_step = start.step;
  for (const PatchState& p : start.patches) was_eaten_.push_back(p.eaten);
  add(start);
}

void PathRecorder::add(const ForagerState& s) {
  // The trace's columns (src/app/trace_columns.hpp), as read_trace reads them back.
  const auto field = [&](TraceField f) { return static_cast<float>(trace_value(f, s, wiring_)); };
  PathSample p;
  p.x = field(TraceField::x);
  p.y = field(TraceField::y);
  p.heading = field(TraceField::heading);
  p.gate = field(TraceField::gate);
  p.stasis = field(TraceField::stasis);
  p.cyclic = field(TraceField::cyclic);
  p.lsi = field(TraceField::lsi);
  p.rsi = field(TraceField::rsi);
  p.ts = field(TraceField::ts);
  p.patches_left = s.patches_left;
  record_.samples.push_back(p);
  last_patches_ = s.patches;
}

void PathRecorder::operator()(const ForagerState& s) {
  add(s);
  for (std::size_t i = 0; i < s.patches.size() && i < was_eaten_.size(); ++i) {
    if (s.patches[i].eaten && !was_eaten_[i]) {
      was_eaten_[i] = true;
      record_.eaten.push_back({s.step, static_cast<int>(i)});
    }
  }
}

PathRecord PathRecorder::take() {
  record_.final_patches = last_patches_;
  return std::move(record_);
}

PathRecord read_trace(const std::filesystem::path& path, const Scenario& scenario) {
  const std::string name = path.string();
  InputFile file(name, "trace file");
  CsvReader csv(file.stream(), file.name());
  std::vector<std::string> header;
  if (!csv.next(header))
    throw InvalidInput(name + ": empty file (expected the header of `unstuck run --trace`)");
  auto column = [&](TraceField f) -> std::optional<std::size_t> {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == trace_column(f).name) return i;
    return std::nullopt;
  };
  auto required = [&](TraceField f) {
    const auto c = column(f);
    if (!c)
      throw InvalidInput(name + ":" + std::to_string(csv.line()) + ": no column '" +
                         trace_column(f).name +
                         "' (expected a trace written by `unstuck run --trace`)");
    return *c;
  };
  using F = TraceField;
  const std::size_t c_step = required(F::step), c_x = required(F::x), c_y = required(F::y),
                    c_gate = required(F::gate), c_stasis = required(F::stasis),
                    c_cyclic = required(F::cyclic), c_left = required(F::patches_left);
  const auto c_heading = column(F::heading), c_lsi = column(F::lsi), c_rsi = column(F::rsi),
             c_ts = column(F::ts);

  PathRecord r;
  for (const PatchDef& d : scenario.arena.patches) {
    PatchState p;
    p.center = d.center;
    p.size = d.size;
    p.radius = scenario.food.radius_per_sqrt_size * std::sqrt(d.size);
    r.final_patches.push_back(p);
  }
  const int n_patches = static_cast<int>(r.final_patches.size());
  int n_food = 0;  // the patches patches_left counts: decoys aside
  for (const PatchDef& d : scenario.arena.patches) n_food += !d.decoy;
  std::vector<std::string> cells;
  long long previous_step = 0;
  int previous_left = n_food;
  // The levels' ranges: the detectors' in [0, 1], the gate's from 0 to the largest weight any
  // condition gives it.
  const double gate_max =
      std::max({scenario.detectors.gate.w_max, scenario.conditions.random_weight,
                scenario.strategies.reward_timeout.weight});
  // A row with a non-finite value is a numerical fault's, as `run --trace` writes it as the last
  // row of a faulted trial: the path is drawn up to it. Anywhere but last it is an error.
  std::string fault_row;
  while (csv.next(cells)) {
    if (!fault_row.empty()) throw InvalidInput(fault_row);
    const std::string where = name + ":" + std::to_string(csv.line());
    bool non_finite = false;
    for (const std::string& cell : cells) {
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      non_finite = non_finite || (!cell.empty() && *end == '\0' && !std::isfinite(v));
    }
    if (non_finite && cells.size() == header.size()) {
      fault_row = where + ": a non-finite value (a numerical fault) before the last row";
      continue;
    }
    if (cells.size() != header.size())
      throw InvalidInput(where + ": expected " + std::to_string(header.size()) +
                         " columns as in the header, got " + std::to_string(cells.size()));
    auto value = [&](std::size_t col) {
      const auto v = parse_finite(cells[col]);
      if (!v)
        throw InvalidInput(where + ": column '" + printable(header[col]) +
                           "': expected a finite number, got '" + printable(cells[col]) + "'");
      return *v;
    };
    auto optional_value = [&](const std::optional<std::size_t>& col) {
      return col ? static_cast<float>(value(*col)) : 0.0f;
    };
    const double step = value(c_step);
    const double left = value(c_left);
    if (step != std::floor(step) || step < 0 || step > 1e15)
      throw InvalidInput(where + ": column 'step': expected a whole number >= 0, got '" +
                         cells[c_step] + "'");
    const long long k = static_cast<long long>(step);
    if (r.samples.empty()) {
      r.first_step = k;
    } else if (k != previous_step + 1) {
      throw InvalidInput(where + ": column 'step': expected " + std::to_string(previous_step + 1) +
                         " (one row per step), got " + cells[c_step]);
    }
    if (left != std::floor(left) || left < 0 || left > previous_left)
      throw InvalidInput(where + ": column 'patches_left': expected a whole number from 0 to " +
                         std::to_string(previous_left) + " (the scenario has " +
                         std::to_string(n_patches) + " patches and they do not come back), got '" +
                         cells[c_left] + "'");
    PathSample s;
    s.x = static_cast<float>(value(c_x));
    s.y = static_cast<float>(value(c_y));
    s.gate = static_cast<float>(value(c_gate));
    s.stasis = static_cast<float>(value(c_stasis));
    s.cyclic = static_cast<float>(value(c_cyclic));
    const auto in_range = [&](std::size_t col, double v, double high, const std::string& rule) {
      if (v < 0.0 || v > high)
        throw InvalidInput(where + ": column '" + header[col] + "': expected " + rule + ", got '" +
                           printable(cells[col]) + "'");
    };
    in_range(c_stasis, value(c_stasis), 1.0, "a level in [0, 1]");
    in_range(c_cyclic, value(c_cyclic), 1.0, "a level in [0, 1]");
    in_range(c_gate, value(c_gate), gate_max,
             "a weight in [0, " + format_double(gate_max) +
                 "] (the largest of detectors.gate.w_max, conditions.random_weight and "
                 "strategies.reward_timeout.weight)");
    s.heading = optional_value(c_heading);
    s.lsi = optional_value(c_lsi);
    s.rsi = optional_value(c_rsi);
    s.ts = optional_value(c_ts);
    s.patches_left = static_cast<std::int32_t>(left);
    if (r.samples.empty() && s.patches_left < n_food) previous_left = s.patches_left;
    // Patches eaten at this step: the uneaten ones nearest the body.
    for (int gone = previous_left - s.patches_left; gone > 0; --gone) {
      int best = -1;
      double best_d = std::numeric_limits<double>::infinity();
      for (int i = 0; i < n_patches; ++i) {
        if (r.final_patches[i].eaten || scenario.arena.patches[i].decoy) continue;
        const double d = norm(r.final_patches[i].center - Vec2{s.x, s.y});
        if (d < best_d) best_d = d, best = i;
      }
      r.final_patches[best].eaten = true;
      r.eaten.push_back({k, best});
    }
    previous_left = s.patches_left;
    previous_step = k;
    r.samples.push_back(s);
  }
  if (r.samples.empty()) throw InvalidInput(name + ": no data rows after the header");
  return r;
}

namespace {

std::string short_number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", v);
  return text;
}

}  // namespace

void check_trace_fits(const PathRecord& record, const Scenario& scenario,
                      const std::string& trace_name, const std::string& scenario_name) {
  const ArenaDef& a = scenario.arena;
  const double r = scenario.body.radius;
  // The body keeps its radius from every solid but for the collision's skin (1e-9 (1 + r));
  // the trace holds float positions (within 1e-7 relative of the double ones).
  const double tol = 1e-3 * (1.0 + r) + 1e-6 * std::max(a.width, a.height);
  auto fail = [&](long long step, const std::string& what) {
    throw InvalidInput(trace_name + ": step " + std::to_string(step) + ": " + what +
                       ": the trace does not fit the scenario " + scenario_name +
                       " (was it recorded in another? name that one with --scenario)");
  };
  auto at = [](const PathSample& s) {
    return "(" + short_number(s.x) + ", " + short_number(s.y) + ")";
  };
  int n_patches = 0;  // decoys aside
  for (const PatchDef& d : a.patches) n_patches += !d.decoy;
  if (!record.samples.empty() && record.first_step == 0 &&
      record.samples.front().patches_left != n_patches)
    fail(0, "patches_left is " + std::to_string(record.samples.front().patches_left) +
                " at the start, the scenario has " + std::to_string(n_patches) +
                " food patches");
  for (std::size_t k = 0; k < record.samples.size(); ++k) {
    const PathSample& s = record.samples[k];
    const long long step = record.first_step + static_cast<long long>(k);
    const Vec2 p{s.x, s.y};
    if (p.x < r - tol || p.x > a.width - r + tol || p.y < r - tol || p.y > a.height - r + tol)
      fail(step, "the body at " + at(s) + " is not inside the arena (" + short_number(a.width) +
                     " x " + short_number(a.height) + ", body radius " + short_number(r) + ")");
    for (std::size_t j = 0; j < a.barriers.size(); ++j) {
      const double d = distance(a.barriers[j], p);
      if (d < r - tol)
        fail(step, "the body at " + at(s) + " overlaps arena.barriers[" + std::to_string(j) +
                       "] (" + short_number(d) + " u from it, body radius " + short_number(r) +
                       ")");
    }
  }
  // A patch is eaten while the body touches it, at the start of the step (the sample before).
  for (const EatenEvent& e : record.eaten) {
    const std::size_t k = static_cast<std::size_t>(e.step - record.first_step);
    const PatchDef& patch = a.patches[static_cast<std::size_t>(e.patch)];
    const double reach = r + scenario.food.radius_per_sqrt_size * std::sqrt(patch.size) + tol;
    double nearest = std::numeric_limits<double>::infinity();
    for (std::size_t q = k == 0 ? 0 : k - 1; q <= k; ++q) {
      const PathSample& s = record.samples[q];
      nearest = std::min(nearest, norm(Vec2{s.x, s.y} - patch.center));
    }
    if (nearest > reach)
      fail(e.step, "patches_left drops, but the body at " + at(record.samples[k]) + " is " +
                       short_number(nearest - reach + tol) +
                       " u short of touching the nearest uneaten patch (arena.patches[" +
                       std::to_string(e.patch) + "])");
  }
}

}  // namespace unstuck::render
