#include "detect_log.hpp"

#include <optional>
#include <string_view>
#include <unordered_map>

#include "csv.hpp"
#include "scenario_toml.hpp"
#include "unstuck/error.hpp"

namespace unstuck {

namespace {

// The header of a sensor log read and its columns chosen: the sensor columns in order, and the
// reward column if there is one. Throws InvalidInput as detect_log says.
struct LogColumns {
  std::vector<std::string> header;
  std::vector<std::size_t> sensors;
  std::optional<std::size_t> reward;
};

LogColumns read_header(CsvReader& csv, const std::string& source, const DetectColumns& columns,
                       std::ostream& notes) {
  LogColumns cols;
  std::vector<std::string>& header = cols.header;
  if (!csv.next(header)) throw InvalidInput(source + ": empty file (expected a header row)");
  // Names to columns through a hash map: linear in the header's width (a log may have
  // hundreds of thousands of columns).
  std::unordered_map<std::string_view, std::size_t> index;
  index.reserve(header.size());
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i].empty())
      throw InvalidInput(source + ":" + std::to_string(csv.line()) + ": column " +
                         std::to_string(i + 1) + " has an empty name");
    if (!index.emplace(header[i], i).second)
      throw InvalidInput(source + ":" + std::to_string(csv.line()) + ": column name '" +
                         printable(header[i]) + "' appears twice");
  }
  auto column = [&](const std::string& name) -> std::optional<std::size_t> {
    const auto it = index.find(name);
    if (it == index.end()) return std::nullopt;
    return it->second;
  };
  const std::optional<std::size_t> reward_col = column(columns.reward);
  cols.reward = reward_col;
  if (!reward_col) {
    if (columns.reward != "reward")
      throw InvalidInput("--reward: no column named '" + printable(columns.reward) + "' in " +
                         source);
    notes << "unstuck: note: " << source
              << " has no 'reward' column; reward is 0 throughout\n";
  }
  std::vector<std::size_t>& sensor_cols = cols.sensors;
  if (!columns.sensors.empty()) {
    for (const std::string& name : columns.sensors) {
      const auto c = column(name);
      if (!c)
        throw InvalidInput("--sensors: no column named '" + printable(name) + "' in " + source);
      sensor_cols.push_back(*c);
    }
  } else {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (reward_col && i == *reward_col) continue;
      if (header[i] == "step" || header[i] == "time") continue;
      sensor_cols.push_back(i);
    }
  }
  if (sensor_cols.empty())
    throw InvalidInput(source + ": no sensor columns (every column is step, time or reward)");
  return cols;
}

// Reads the next row's sensor values into sample and returns its reward; false at the end.
bool read_row(CsvReader& csv, const std::string& source, const LogColumns& cols,
              std::vector<std::string>& cells, std::vector<double>& sample, double& reward) {
  if (!csv.next(cells)) return false;
  const std::vector<std::string>& header = cols.header;
  const std::string where = source + ":" + std::to_string(csv.line());
  if (cells.size() != header.size()) {
    throw InvalidInput(where + ": expected " + std::to_string(header.size()) +
                       " columns as in the header, got " + std::to_string(cells.size()));
  }
  auto value = [&](std::size_t col) {
    const auto v = parse_finite(cells[col]);
    if (!v) {
      throw InvalidInput(where + ": column " + std::to_string(col + 1) + " ('" +
                         printable(header[col]) + "'): expected a finite number, got '" +
                         printable(cells[col]) + "'");
    }
    return *v;
  };
  sample.resize(cols.sensors.size());
  for (std::size_t i = 0; i < cols.sensors.size(); ++i) sample[i] = value(cols.sensors[i]);
  reward = cols.reward ? value(*cols.reward) : 0.0;
  return true;
}

}  // namespace

SensorLog read_sensor_log(std::istream& in, const std::string& source,
                          const DetectColumns& columns, std::ostream& notes) {
  CsvReader csv(in, source);
  const LogColumns cols = read_header(csv, source, columns, notes);
  SensorLog log;
  for (const std::size_t c : cols.sensors) log.sensors.push_back(cols.header[c]);
  std::vector<std::string> cells;
  std::vector<double> sample;
  double reward = 0.0;
  while (read_row(csv, source, cols, cells, sample, reward)) {
    log.values.insert(log.values.end(), sample.begin(), sample.end());
    log.reward.push_back(reward);
  }
  if (log.reward.empty()) throw InvalidInput(source + ": no data rows after the header");
  return log;
}

long long detect_log(std::istream& in, const std::string& source, const DetectColumns& columns,
                     const DetectorParams& params, const std::function<std::ostream&()>& open_output,
                     std::ostream& notes, CycleDetectorKind cycle_kind,
                     const std::atomic<bool>* stop) {
  CsvReader csv(in, source);
  const LogColumns cols = read_header(csv, source, columns, notes);
  const std::size_t n = cols.sensors.size();

  StasisDetector stasis(params.stasis, n, params.dt);
  // Only the detector asked for runs.
  std::optional<CycleDetector> interval;
  std::optional<RecurrenceDetector> recurrence;
  if (cycle_kind == CycleDetectorKind::recurrence)
    recurrence.emplace(params.recurrence, n, params.dt);
  else
    interval.emplace(params.cycle, n, params.dt);
  std::ostream& out = open_output();
  out << "step,stasis,cyclic,gate\n";
  std::vector<std::string> cells;
  std::vector<double> sample(n);
  double reward = 0.0;
  long long k = 0;
  while (read_row(csv, source, cols, cells, sample, reward)) {
    if ((k & 0x3FF) == 0 && stop != nullptr && stop->load(std::memory_order_relaxed)) return k;
    const double sigma = stasis.observe(sample, reward);
    const double c = interval ? interval->observe(sample) : recurrence->observe(sample);
    out << k << ',' << format_double(sigma) << ',' << format_double(c) << ','
        << format_double(gate_weight(params.gate, sigma, c)) << '\n';
    ++k;
  }
  if (k == 0) throw InvalidInput(source + ": no data rows after the header");
  return k;
}


}  // namespace unstuck
