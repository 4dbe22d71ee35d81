#include "journal.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "unstuck/error.hpp"

namespace unstuck {

namespace {

using json = nlohmann::ordered_json;

// Format 2 added "starts"; a format-1 journal (unstuck before --starts) has none, and its
// trials started independently.
constexpr int kFormat = 2;

std::string hex64(std::uint64_t v) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(v));
  return text;
}

std::string conditions_text(const std::vector<Condition>& cs) {
  std::string out;
  for (Condition c : cs) out += (out.empty() ? "" : ",") + std::string(c.name());
  return out;
}

// Field access that names the line and the key when the journal is not what we wrote.
class LineReader {
 public:
  LineReader(const json& j, std::string where) : j_(j), where_(std::move(where)) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw InvalidInput(where_ + ": " + what);
  }
  const json& field(const char* key) const {
    const auto it = j_.find(key);
    if (it == j_.end()) fail(std::string("missing key '") + key + "'");
    return *it;
  }
  std::uint64_t u64(const char* key) const {
    const json& v = field(key);
    if (!v.is_number_unsigned()) fail(std::string("'") + key + "': expected an unsigned integer");
    return v.get<std::uint64_t>();
  }
  long long i64(const char* key, long long lo, long long hi) const {
    const json& v = field(key);
    if (!v.is_number_integer()) fail(std::string("'") + key + "': expected an integer");
    const bool too_big =
        v.is_number_unsigned() && v.get<std::uint64_t>() > static_cast<std::uint64_t>(hi);
    const long long x = too_big ? hi : v.get<long long>();
    if (too_big || x < lo || x > hi)
      fail(std::string("'") + key + "': expected an integer in [" + std::to_string(lo) + ", " +
           std::to_string(hi) + "], got " + v.dump());
    return x;
  }
  bool boolean(const char* key) const {
    const json& v = field(key);
    if (!v.is_boolean()) fail(std::string("'") + key + "': expected true or false");
    return v.get<bool>();
  }
  std::string text(const char* key) const {
    const json& v = field(key);
    if (!v.is_string()) fail(std::string("'") + key + "': expected a string");
    return v.get<std::string>();
  }
  void only(std::initializer_list<const char*> keys) const {
    for (const auto& [key, value] : j_.items()) {
      bool known = false;
      for (const char* k : keys) known = known || key == k;
      if (!known) fail("unknown key '" + key + "'");
    }
  }

 private:
  const json& j_;
  std::string where_;
};

JournalHeader parse_header(const json& j, const std::string& where) {
  if (!j.is_object()) throw InvalidInput(where + ": expected the journal header object");
  LineReader r(j, where);
  const long long format = r.i64("unstuck_journal", 0, 1'000'000);
  if (format != 1 && format != kFormat)
    r.fail("unsupported journal format (expected unstuck_journal = 1 or 2)");
  if (format == 1)
    r.only({"unstuck_journal", "seed", "trials", "max_steps", "conditions", "scenario_hash"});
  else
    r.only({"unstuck_journal", "seed", "trials", "max_steps", "conditions", "scenario_hash",
            "starts"});
  JournalHeader h;
  if (format == 1) {
    h.starts = Starts::independent;
  } else {
    const std::string starts = r.text("starts");
    const std::optional<Starts> parsed = parse_starts(starts);
    if (!parsed) r.fail("'starts': expected \"independent\" or \"shared\", got \"" + starts + "\"");
    h.starts = *parsed;
  }
  h.seed = r.u64("seed");
  h.trials = static_cast<int>(r.i64("trials", 1, 1'000'000));
  h.max_steps = r.i64("max_steps", 1, 1'000'000'000'000LL);
  const json& cs = r.field("conditions");
  if (!cs.is_array() || cs.empty()) r.fail("'conditions': expected a non-empty list of names");
  for (const json& c : cs) {
    const auto parsed = c.is_string() ? parse_condition(c.get<std::string>()) : std::nullopt;
    if (!parsed)
      r.fail("'conditions': unknown condition " + c.dump() + " (expected " + condition_choices() +
             ")");
    h.conditions.push_back(*parsed);
  }
  const std::string hash = r.text("scenario_hash");
  std::uint64_t value = 0;
  if (hash.size() != 16 || hash.find_first_not_of("0123456789abcdef") != std::string::npos ||
      std::from_chars(hash.data(), hash.data() + hash.size(), value, 16).ec != std::errc())
    r.fail("'scenario_hash': expected 16 lowercase hex digits");
  h.scenario_hash = value;
  return h;
}

}  // namespace

JournalHeader journal_header(const ExperimentConfig& config, std::uint64_t scenario_hash) {
  return {config.seed, config.trials, config.max_steps, config.conditions, scenario_hash,
          config.starts};
}

namespace {

// A journal is a regular file this program wrote: anything else at its path is refused before
// it is opened (a FIFO would block the open forever, a directory read as empty).
void require_journal_file(const std::filesystem::path& path) {
  struct stat st = {};
  if (::stat(path.c_str(), &st) != 0 || S_ISREG(st.st_mode)) return;
  const char* kind = S_ISDIR(st.st_mode)    ? "a directory"
                     : S_ISFIFO(st.st_mode) ? "a FIFO"
                     : S_ISSOCK(st.st_mode) ? "a socket"
                                            : "a device";
  throw InvalidInput(path.string() + ": expected a journal (a regular file a run writes), got " +
                     kind);
}

}  // namespace

JournalContents read_journal(const std::filesystem::path& path) {
  const std::string name = path.string();
  require_journal_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InvalidInput(name + ": cannot open the journal: " + std::strerror(errno));
  JournalContents out;
  std::string line;
  long long number = 0;
  std::uintmax_t offset = 0;
  std::vector<long long> first_line;  // where each trial was recorded, for duplicate messages
  bool have_header = false;
  while (std::getline(in, line)) {
    ++number;
    const bool complete = !in.eof();  // getline stopped at a newline
    const std::string where = name + ":" + std::to_string(number);
    if (!complete && !have_header)
      throw InvalidInput(where + ": incomplete journal header (the run was killed as it started)");
    json j;
    try {
      j = json::parse(line);
    } catch (const json::parse_error& e) {
      // A kill while a line was being written leaves it without its newline: drop it.
      if (!complete && have_header) {
        out.torn_tail = true;
        break;
      }
      throw InvalidInput(where + ": malformed journal line (" + std::string(e.what()) + ")");
    }
    if (!complete && have_header) {
      // Parsed, but its newline is missing: treat it as torn too, the trial runs again.
      out.torn_tail = true;
      break;
    }
    if (!have_header) {
      out.header = parse_header(j, where);
      have_header = true;
      const std::size_t n = out.header.conditions.size() * static_cast<std::size_t>(out.header.trials);
      out.results.assign(n, std::nullopt);
      first_line.assign(n, 0);
      offset += line.size() + (complete ? 1 : 0);
      out.valid_bytes = offset;
      continue;
    }
    if (!j.is_object()) throw InvalidInput(where + ": expected a trial object");
    const LineReader r(j, where);
    r.only({"condition", "trial", "seed", "found_all", "steps", "patches_eaten", "failure",
            "fault_step", "rungs", "rung_failures", "gave_up"});
    const JournalHeader& h = out.header;
    const std::string cname = r.text("condition");
    std::size_t ci = h.conditions.size();
    for (std::size_t i = 0; i < h.conditions.size(); ++i) {
      if (h.conditions[i].name() == cname) ci = i;
    }
    if (ci == h.conditions.size())
      r.fail("condition '" + cname + "' is not one of the header's (" +
             conditions_text(h.conditions) + ")");
    const int trial = static_cast<int>(r.i64("trial", 0, h.trials - 1));
    TrialResult t;
    t.seed = r.u64("seed");
    if (t.seed != trial_seed(h.seed, h.conditions[ci], trial))
      r.fail("'seed' is not the derived seed of trial " + std::to_string(trial) + " of " + cname +
             " under experiment seed " + std::to_string(h.seed));
    t.found_all = r.boolean("found_all");
    t.steps = r.i64("steps", 0, h.max_steps);
    t.patches_eaten = static_cast<int>(r.i64("patches_eaten", 0, 1'000'000'000));
    const json& failure = r.field("failure");
    if (failure.is_null()) {
      t.failure = Failure::none;
    } else {
      const std::string f = failure.is_string() ? failure.get<std::string>() : "";
      bool known = false;
      for (Failure k : {Failure::stasis, Failure::cycle, Failure::other, Failure::numerical}) {
        if (f == failure_name(k)) {
          t.failure = k;
          known = true;
        }
      }
      if (!known) r.fail("'failure': expected null, \"stasis\", \"cycle\", \"other\" or \"numerical\"");
    }
    if (t.found_all != (t.failure == Failure::none))
      r.fail("'found_all' and 'failure' disagree");
    t.fault_step = r.i64("fault_step", -1, h.max_steps);
    // progress-recovery's counts, journaled only where one is not zero.
    if (j.contains("rungs")) {
      const json& rungs = j["rungs"];
      if (!rungs.is_array() || rungs.size() != 4)
        r.fail("'rungs': expected an array of 4 counts (clear, spin, wait, back up)");
      for (std::size_t i = 0; i < 4; ++i) {
        if (!rungs[i].is_number_integer() || rungs[i].get<long long>() < 0 ||
            rungs[i].get<long long>() > h.max_steps)
          r.fail("'rungs': expected counts from 0 to the step limit");
        t.rungs[i] = rungs[i].get<long long>();
      }
    }
    if (j.contains("rung_failures")) t.rung_failures = r.i64("rung_failures", 0, h.max_steps);
    if (j.contains("gave_up")) t.gave_up = r.i64("gave_up", 0, h.max_steps);
    if ((t.fault_step >= 0) != (t.failure == Failure::numerical))
      r.fail("'fault_step' must be >= 0 exactly when failure is \"numerical\"");
    const std::size_t slot = ci * static_cast<std::size_t>(h.trials) + static_cast<std::size_t>(trial);
    offset += line.size() + 1;
    out.valid_bytes = offset;
    // A trial run twice (by two sessions) gives the same result each time, since it depends on
    // its seed alone: a repeat that agrees is harmless; one that disagrees is not this journal.
    if (out.results[slot]) {
      if (*out.results[slot] != t)
        r.fail("trial " + std::to_string(trial) + " of " + cname +
               " is journaled twice with different results (first at line " +
               std::to_string(first_line[slot]) + ")");
      continue;
    }
    out.results[slot] = t;
    first_line[slot] = number;
    ++out.finished;
  }
  if (!have_header) throw InvalidInput(name + ": empty journal (expected a header line)");
  return out;
}

void require_same_experiment(const JournalHeader& journal, const JournalHeader& run,
                             const std::string& journal_path) {
  const std::string head = ": the journal " + journal_path + " was written with ";
  auto differ = [&](const std::string& flag, const std::string& what, const std::string& was,
                    const std::string& now) {
    throw InvalidInput(flag + head + what + " " + was + ", this run has " + now +
                       " (a journal is only resumed by the same experiment)");
  };
  if (journal.seed != run.seed)
    differ("--seed", "seed", std::to_string(journal.seed), std::to_string(run.seed));
  if (journal.trials != run.trials)
    differ("--trials", "trials", std::to_string(journal.trials), std::to_string(run.trials));
  if (journal.max_steps != run.max_steps)
    differ("--max-steps", "max steps", std::to_string(journal.max_steps),
           std::to_string(run.max_steps));
  if (journal.conditions != run.conditions)
    differ("--conditions", "conditions", conditions_text(journal.conditions),
           conditions_text(run.conditions));
  if (journal.starts != run.starts)
    differ("--starts", "starts", std::string(starts_name(journal.starts)),
           std::string(starts_name(run.starts)));
  if (journal.scenario_hash != run.scenario_hash)
    differ("--scenario/--set", "a scenario of hash", hex64(journal.scenario_hash),
           "a scenario of hash " + hex64(run.scenario_hash));
}

JournalWriter::JournalWriter(std::filesystem::path path, JournalHeader header, int fd)
    : path_(std::move(path)), header_(std::move(header)), fd_(fd) {}

JournalWriter::JournalWriter(JournalWriter&& other) noexcept
    : path_(std::move(other.path_)),
      header_(std::move(other.header_)),
      fd_(other.fd_),
      sync_interval_(other.sync_interval_),
      last_sync_(other.last_sync_),
      syncs_(other.syncs_) {
  other.fd_ = -1;
}

JournalWriter::~JournalWriter() {
  if (fd_ >= 0) ::close(fd_);
}

bool journal_records_a_run(const std::filesystem::path& path) {
  require_journal_file(path);
  std::ifstream in(path, std::ios::binary);
  std::string first;
  return in && std::getline(in, first) && !in.eof();
}

JournalWriter JournalWriter::create(const std::filesystem::path& path, const JournalHeader& header) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0)
    throw std::runtime_error(path.string() + ": cannot create the journal: " + std::strerror(errno));
  JournalWriter w(path, header, fd);
  // A journal whose header could not be written (a full disk) records no run: it goes, so
  // that it does not stand in the way of the next attempt.
  struct RemoveUnlessWritten {
    const std::filesystem::path& path;
    bool written = false;
    ~RemoveUnlessWritten() {
      if (!written) ::unlink(path.c_str());
    }
  } cleanup{path};
  json h;
  h["unstuck_journal"] = kFormat;
  h["seed"] = header.seed;
  h["trials"] = header.trials;
  h["max_steps"] = header.max_steps;
  json cs = json::array();
  for (Condition c : header.conditions) cs.push_back(std::string(c.name()));
  h["conditions"] = cs;
  h["scenario_hash"] = hex64(header.scenario_hash);
  h["starts"] = std::string(starts_name(header.starts));
  w.write_line(h.dump());
  w.sync();
  cleanup.written = true;
  return w;
}

JournalWriter JournalWriter::append_to(const std::filesystem::path& path,
                                       const JournalHeader& header, std::uintmax_t valid_bytes) {
  std::error_code ec;
  std::filesystem::resize_file(path, valid_bytes, ec);
  if (ec) throw std::runtime_error(path.string() + ": cannot trim the journal: " + ec.message());
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd < 0)
    throw std::runtime_error(path.string() + ": cannot open the journal: " + std::strerror(errno));
  return JournalWriter(path, header, fd);
}

void JournalWriter::append(std::size_t condition_index, int trial, const TrialResult& r) {
  json j;
  j["condition"] = std::string(header_.conditions.at(condition_index).name());
  j["trial"] = trial;
  j["seed"] = r.seed;
  j["found_all"] = r.found_all;
  j["steps"] = r.steps;
  j["patches_eaten"] = r.patches_eaten;
  j["failure"] = r.failure == Failure::none ? json(nullptr) : json(std::string(failure_name(r.failure)));
  j["fault_step"] = r.fault_step;
  if (r.rungs != std::array<long long, 4>{} || r.rung_failures != 0 || r.gave_up != 0) {
    j["rungs"] = r.rungs;
    j["rung_failures"] = r.rung_failures;
    j["gave_up"] = r.gave_up;
  }
  write_line(j.dump());
  // A trial takes milliseconds to minutes; an fsync per trial could cost more than the trials,
  // so the journal reaches the disk at most sync_interval_ after a trial ends.
  if (std::chrono::duration<double>(std::chrono::steady_clock::now() - last_sync_).count() >=
      sync_interval_)
    sync();
}

void JournalWriter::write_line(const std::string& text) {
  // One write(2) per line with O_APPEND: the line reaches the kernel whole or, if the process is
  // killed inside the call, as a prefix without its newline, which read_journal drops.
  const std::string line = text + "\n";
  std::size_t done = 0;
  while (done < line.size()) {
    const ssize_t n = ::write(fd_, line.data() + done, line.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(path_.string() + ": journal write failed: " + std::strerror(errno));
    }
    done += static_cast<std::size_t>(n);
  }
}

void JournalWriter::sync() {
  if (fd_ < 0) return;
  if (::fsync(fd_) != 0 && errno != EINVAL)
    throw std::runtime_error(path_.string() + ": journal sync failed: " + std::strerror(errno));
  ++syncs_;
  last_sync_ = std::chrono::steady_clock::now();
}

ExperimentJournal::ExperimentJournal(std::filesystem::path path, JournalHeader header,
                                     std::optional<JournalContents> resumed, JournalWriter writer)
    : path_(std::move(path)), header_(std::move(header)), resumed_(std::move(resumed)) {
  writer_.emplace(std::move(writer));
  if (resumed_) finished_before_ = static_cast<long long>(resumed_->finished);
}

ExperimentJournal ExperimentJournal::start(const std::filesystem::path& path,
                                           const JournalHeader& header) {
  return ExperimentJournal(path, header, std::nullopt, JournalWriter::create(path, header));
}

ExperimentJournal ExperimentJournal::resume(const std::filesystem::path& path,
                                            const JournalHeader& header, JournalContents contents) {
  require_same_experiment(contents.header, header, path.string());
  JournalWriter writer = JournalWriter::append_to(path, header, contents.valid_bytes);
  return ExperimentJournal(path, header, std::move(contents), std::move(writer));
}

ExperimentHooks ExperimentJournal::hooks(std::atomic<bool>& stop,
                                         std::function<void(const TrialResult&)> after) {
  ExperimentHooks h;
  if (resumed_) h.known = [this](std::size_t ci, int trial) { return resumed_->at(ci, trial); };
  h.on_trial = [this, &stop, after = std::move(after)](std::size_t ci, int trial,
                                                       const TrialResult& r) {
    steps_now_ += r.steps;
    if (!error_.empty()) return;
    try {
      writer_->append(ci, trial, r);
      ++finished_now_;
    } catch (const std::exception& e) {
      // Without a journal, finished work could be lost: stop as if interrupted, then fail.
      error_ = e.what();
      stop.store(true);
    }
    if (after) after(r);
  };
  h.stop = &stop;
  return h;
}

}  // namespace unstuck
