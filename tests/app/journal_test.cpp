// The run journal: what is appended reads back; a torn last line is dropped; anything else
// malformed, or from another experiment, is refused with the file, line and key.
#include "journal.hpp"

#include <gtest/gtest.h>

#include "cli_process.hpp"
#include "condition_names.hpp"
#include "unstuck/error.hpp"

namespace unstuck {
namespace {

using testing::read_text;
using testing::scratch_dir;
using testing::write_text;

JournalHeader header() {
  return {7, 3, 5000, {testing::condition("random"), testing::condition("stasis+cyclic")},
          0x0123456789abcdefull};
}

TrialResult result_for(const JournalHeader& h, std::size_t ci, int trial, Failure f) {
  TrialResult r;
  r.seed = trial_seed(h.seed, h.conditions[ci], trial);
  r.found_all = f == Failure::none;
  r.steps = 100 * (trial + 1) + static_cast<long long>(ci);
  r.patches_eaten = r.found_all ? 2 : 1;
  r.failure = f;
  r.fault_step = f == Failure::numerical ? 42 : -1;
  return r;
}

std::string error_of(const std::filesystem::path& p) {
  try {
    read_journal(p);
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

TEST(Journal, AppendedTrialsReadBackExactly) {
  const auto dir = scratch_dir("journal_roundtrip");
  const auto path = dir / kJournalName;
  const JournalHeader h = header();
  {
    JournalWriter w = JournalWriter::create(path, h);
    w.append(0, 2, result_for(h, 0, 2, Failure::none));
    w.append(1, 0, result_for(h, 1, 0, Failure::cycle));
    w.append(1, 1, result_for(h, 1, 1, Failure::numerical));
  }
  const JournalContents j = read_journal(path);
  EXPECT_EQ(j.header, h);
  EXPECT_EQ(j.finished, 3u);
  EXPECT_FALSE(j.torn_tail);
  EXPECT_EQ(j.valid_bytes, std::filesystem::file_size(path));
  EXPECT_EQ(j.at(0, 2), result_for(h, 0, 2, Failure::none));
  EXPECT_EQ(j.at(1, 0), result_for(h, 1, 0, Failure::cycle));
  EXPECT_EQ(j.at(1, 1), result_for(h, 1, 1, Failure::numerical));
  EXPECT_FALSE(j.at(0, 0).has_value());
  EXPECT_FALSE(j.at(1, 2).has_value());
}

TEST(Journal, ProgressRecoverysRungCountsReadBackAndBadOnesAreRefused) {
  const auto dir = scratch_dir("journal_rungs");
  const auto path = dir / kJournalName;
  const JournalHeader h = header();
  TrialResult r = result_for(h, 0, 1, Failure::stasis);
  r.rungs = {7, 6, 5, 4};
  r.rung_failures = 2;
  r.gave_up = 1;
  {
    JournalWriter w = JournalWriter::create(path, h);
    w.append(0, 1, r);
    w.append(1, 0, result_for(h, 1, 0, Failure::none));  // no counts: no keys
  }
  const std::string text = read_text(path);
  EXPECT_NE(text.find("\"rungs\":[7,6,5,4],\"rung_failures\":2,\"gave_up\":1"),
            std::string::npos)
      << text;
  EXPECT_EQ(text.find("rungs"), text.rfind("rungs")) << "only the trial with counts has them";
  const JournalContents j = read_journal(path);
  EXPECT_EQ(j.at(0, 1), r);
  EXPECT_EQ(j.at(1, 0), result_for(h, 1, 0, Failure::none));
  std::string bad = text;
  bad.replace(bad.find("[7,6,5,4]"), 9, "[7,6,5]");
  write_text(path, bad);
  EXPECT_NE(error_of(path).find("'rungs': expected an array of 4 counts"), std::string::npos)
      << error_of(path);
}

TEST(Journal, AppendsReachTheDiskAtMostASyncIntervalApart) {
  const auto dir = scratch_dir("journal_sync");
  const auto path = dir / kJournalName;
  const JournalHeader h = header();
  JournalWriter every = JournalWriter::create(path, h);
  EXPECT_EQ(every.syncs(), 1);  // the header
  EXPECT_EQ(every.sync_interval(), 1.0);
  every.set_sync_interval(0.0);
  every.append(0, 0, result_for(h, 0, 0, Failure::none));
  every.append(0, 1, result_for(h, 0, 1, Failure::none));
  EXPECT_EQ(every.syncs(), 3);

  JournalWriter rarely = JournalWriter::create(dir / "other.jsonl", h);
  rarely.set_sync_interval(3600.0);
  for (int t = 0; t < 3; ++t) rarely.append(1, t, result_for(h, 1, t, Failure::none));
  EXPECT_EQ(rarely.syncs(), 1);
  EXPECT_EQ(read_journal(dir / "other.jsonl").finished, 3u);  // written, if not yet synced
}

TEST(Journal, TornLastLineIsDroppedAndTrimmedBeforeAppending) {
  const auto dir = scratch_dir("journal_torn");
  const auto path = dir / kJournalName;
  const JournalHeader h = header();
  {
    JournalWriter w = JournalWriter::create(path, h);
    w.append(0, 0, result_for(h, 0, 0, Failure::none));
  }
  const auto whole = std::filesystem::file_size(path);
  // A kill in the middle of a write leaves a prefix of a line without its newline.
  std::string text = read_text(path) + "{\"condition\":\"random\",\"tri";
  write_text(path, text);
  JournalContents j = read_journal(path);
  EXPECT_TRUE(j.torn_tail);
  EXPECT_EQ(j.finished, 1u);
  EXPECT_EQ(j.valid_bytes, whole);
  {
    JournalWriter w = JournalWriter::append_to(path, h, j.valid_bytes);
    w.append(0, 1, result_for(h, 0, 1, Failure::other));
  }
  j = read_journal(path);
  EXPECT_FALSE(j.torn_tail);
  EXPECT_EQ(j.finished, 2u);
  EXPECT_EQ(j.at(0, 1), result_for(h, 0, 1, Failure::other));

  // A complete object whose newline never made it is also torn: that trial runs again.
  write_text(path, read_text(path) + "{\"x\":1}");
  EXPECT_TRUE(read_journal(path).torn_tail);
}

TEST(Journal, MalformedLinesAreRefusedWithFileAndLine) {
  const auto dir = scratch_dir("journal_malformed");
  const auto path = dir / kJournalName;
  const JournalHeader h = header();
  std::string good_header, good_line;
  {
    JournalWriter w = JournalWriter::create(path, h);
    w.append(0, 0, result_for(h, 0, 0, Failure::none));
  }
  const std::string base = read_text(path);
  const std::string name = path.string();

  write_text(path, base + "not json\n" + base.substr(base.find('\n') + 1));
  EXPECT_NE(error_of(path).find(name + ":3: malformed journal line"), std::string::npos)
      << error_of(path);

  write_text(path, "");
  EXPECT_NE(error_of(path).find("empty journal"), std::string::npos);

  write_text(path, "{\"unstuck_journal\":1,\"seed\":7}\n");
  EXPECT_NE(error_of(path).find(":1: missing key 'trials'"), std::string::npos) << error_of(path);

  auto with_line = [&](const std::string& line) {
    write_text(path, base + line + "\n");
    return error_of(path);
  };
  const std::uint64_t s01 = trial_seed(7, testing::condition("random"), 1);
  const std::string seed01 = std::to_string(s01);
  EXPECT_NE(with_line("{\"condition\":\"random\",\"trial\":1,\"seed\":5,\"found_all\":true,"
                      "\"steps\":9,\"patches_eaten\":1,\"failure\":null,\"fault_step\":-1}")
                .find(":3: 'seed' is not the derived seed"),
            std::string::npos);
  EXPECT_NE(with_line("{\"condition\":\"random\",\"trial\":3,\"seed\":" + seed01 +
                      ",\"found_all\":true,\"steps\":9,\"patches_eaten\":1,\"failure\":null,"
                      "\"fault_step\":-1}")
                .find("'trial': expected an integer in [0, 2]"),
            std::string::npos);
  EXPECT_NE(with_line("{\"condition\":\"stasis\",\"trial\":1,\"seed\":" + seed01 +
                      ",\"found_all\":true,\"steps\":9,\"patches_eaten\":1,\"failure\":null,"
                      "\"fault_step\":-1}")
                .find("condition 'stasis' is not one of the header's (random,stasis+cyclic)"),
            std::string::npos);
  EXPECT_NE(with_line("{\"condition\":\"random\",\"trial\":1,\"seed\":" + seed01 +
                      ",\"found_all\":true,\"steps\":9,\"patches_eaten\":1,\"failure\":\"cycle\","
                      "\"fault_step\":-1}")
                .find("'found_all' and 'failure' disagree"),
            std::string::npos);
  EXPECT_NE(with_line("{\"condition\":\"random\",\"trial\":1,\"seed\":" + seed01 +
                      ",\"found_all\":true,\"steps\":9999,\"patches_eaten\":1,\"failure\":null,"
                      "\"fault_step\":-1}")
                .find("'steps': expected an integer in [0, 5000]"),
            std::string::npos);
  EXPECT_NE(with_line("{\"condition\":\"random\",\"trial\":1,\"seed\":" + seed01 +
                      ",\"found_all\":true,\"steps\":9,\"patches_eaten\":1,\"failure\":null,"
                      "\"fault_step\":-1,\"extra\":0}")
                .find("unknown key 'extra'"),
            std::string::npos);
  // The trial that is already in `base`, once more but with another result.
  std::string again = base.substr(base.find('\n') + 1, base.size() - base.find('\n') - 2);
  again.replace(again.find("\"steps\":"), 8, "\"steps\":1");
  EXPECT_NE(with_line(again).find(":3: trial 0 of random is journaled twice with different results "
                                  "(first at line 2)"),
            std::string::npos)
      << with_line(again);
}

// Two sessions that ran the same trial (each trial depends on its seed alone) wrote the same
// line twice: the journal is read as if once.
TEST(Journal, ATrialJournaledTwiceWithTheSameResultIsReadOnce) {
  const auto dir = scratch_dir("journal_duplicate");
  const auto path = dir / kJournalName;
  const JournalHeader h = header();
  {
    JournalWriter w = JournalWriter::create(path, h);
    w.append(0, 1, result_for(h, 0, 1, Failure::none));
    w.append(1, 2, result_for(h, 1, 2, Failure::cycle));
    w.append(0, 1, result_for(h, 0, 1, Failure::none));
  }
  const JournalContents j = read_journal(path);
  EXPECT_EQ(j.finished, 2u);
  EXPECT_EQ(j.at(0, 1), result_for(h, 0, 1, Failure::none));
  EXPECT_EQ(j.at(1, 2), result_for(h, 1, 2, Failure::cycle));
  EXPECT_EQ(j.valid_bytes, std::filesystem::file_size(path));
}

// An empty journal, or one whose header was cut short, records no run; a complete header does.
TEST(Journal, AnEmptyJournalRecordsNoRun) {
  const auto dir = scratch_dir("journal_empty");
  const auto path = dir / kJournalName;
  EXPECT_FALSE(journal_records_a_run(path));  // absent
  write_text(path, "");
  EXPECT_FALSE(journal_records_a_run(path));
  { JournalWriter::create(path, header()); }
  const std::string whole = read_text(path);
  EXPECT_TRUE(journal_records_a_run(path));
  write_text(path, whole.substr(0, whole.size() / 2));
  EXPECT_FALSE(journal_records_a_run(path));
}

TEST(Journal, AnotherExperimentIsRefusedNamingTheFlag) {
  const JournalHeader h = header();
  EXPECT_NO_THROW(require_same_experiment(h, h, "j"));
  auto message = [&](JournalHeader other) {
    try {
      require_same_experiment(h, other, "DIR/journal.jsonl");
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  JournalHeader o = h;
  o.seed = 8;
  EXPECT_EQ(message(o).rfind("--seed: the journal DIR/journal.jsonl was written with seed 7, "
                             "this run has 8",
                             0),
            0u)
      << message(o);
  o = h;
  o.trials = 4;
  EXPECT_EQ(message(o).rfind("--trials:", 0), 0u);
  o = h;
  o.max_steps = 1;
  EXPECT_EQ(message(o).rfind("--max-steps:", 0), 0u);
  o = h;
  o.conditions = {testing::condition("stasis+cyclic"), testing::condition("random")};
  EXPECT_EQ(message(o).rfind("--conditions:", 0), 0u);
  o = h;
  o.scenario_hash = 1;
  EXPECT_EQ(message(o).rfind("--scenario/--set:", 0), 0u);
  EXPECT_NE(message(o).find("0123456789abcdef"), std::string::npos);
  o = h;
  o.starts = Starts::shared;
  EXPECT_EQ(message(o).rfind("--starts: the journal DIR/journal.jsonl was written with starts "
                             "independent, this run has shared",
                             0),
            0u)
      << message(o);
}

// The header names how starts were drawn; a format-1 journal (before --starts) has no
// "starts" and reads as independent starts, which is how its trials were run.
TEST(Journal, HeaderRecordsTheStartsAndFormatOneMeansIndependent) {
  const auto dir = scratch_dir("journal_starts");
  const auto path = dir / kJournalName;
  for (const Starts starts : {Starts::shared, Starts::independent}) {
    JournalHeader h = header();
    h.starts = starts;
    { JournalWriter::create(path, h); }
    EXPECT_NE(read_text(path).find("\"starts\":\"" + std::string(starts_name(starts)) + "\""),
              std::string::npos);
    EXPECT_EQ(read_journal(path).header, h);
  }
  const std::string v1 =
      "{\"unstuck_journal\":1,\"seed\":7,\"trials\":3,\"max_steps\":5000,"
      "\"conditions\":[\"random\"],\"scenario_hash\":\"0123456789abcdef\"}\n";
  write_text(path, v1);
  EXPECT_EQ(read_journal(path).header.starts, Starts::independent);
  write_text(path, v1.substr(0, v1.size() - 2) + ",\"starts\":\"shared\"}\n");
  EXPECT_NE(error_of(path).find(":1: unknown key 'starts'"), std::string::npos) << error_of(path);
  std::string v2 = v1;
  v2.replace(v2.find(":1,"), 3, ":2,");
  write_text(path, v2);
  EXPECT_NE(error_of(path).find(":1: missing key 'starts'"), std::string::npos) << error_of(path);
  write_text(path, v2.substr(0, v2.size() - 2) + ",\"starts\":\"paired\"}\n");
  EXPECT_NE(error_of(path).find("'starts': expected \"independent\" or \"shared\""),
            std::string::npos)
      << error_of(path);
  v2.replace(v2.find(":2,"), 3, ":3,");
  write_text(path, v2);
  EXPECT_NE(error_of(path).find("expected unstuck_journal = 1 or 2"), std::string::npos)
      << error_of(path);
}

}  // namespace
}  // namespace unstuck
