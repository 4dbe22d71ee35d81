// The condition table: the built-in rows (names, seed slots, the paper's Table 1), the checks a
// table must pass, and a table with rows added, which every part of unstuck must run and show
// with no other change: the step at every lane width, seeds, results.json, the journal, the
// figures and the report.
#include "unstuck/conditions.hpp"

#include <gtest/gtest.h>

#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "condition_names.hpp"
#include "condition_text.hpp"
#include "figure_set.hpp"
#include "journal.hpp"
#include "recorded_figures.hpp"
#include "report.hpp"
#include "results_json.hpp"
#include "scratch_dir.hpp"
#include "times_figure.hpp"
#include "unstuck/experiment.hpp"
#include "unstuck/random.hpp"
#include "unstuck/trial.hpp"

namespace unstuck {
namespace {

std::vector<std::string> names() {
  std::vector<std::string> out;
  for (const ConditionDef& d : condition_table()) out.emplace_back(d.name);
  return out;
}

// The built-in rows with a paper row: the paper's experiment, the table the other tests extend.
std::vector<ConditionDef> paper_rows() {
  std::vector<ConditionDef> out;
  for (const ConditionDef& d : condition_table())
    if (d.paper) out.push_back(d);
  return out;
}

TEST(Conditions, TheBuiltInTableIsThePapersFiveThenStasisRecurrenceAndTheEscapeStrategies) {
  EXPECT_EQ(names(), (std::vector<std::string>{"reactive", "random", "stasis", "stasis+noise",
                                               "stasis+cyclic", "stasis+recurrence",
                                               "progress+recovery", "progress+random-turn",
                                               "reward-timeout", "levy", "avoid-past"}));
  EXPECT_EQ(condition_table_error(condition_table()), "");
  EXPECT_EQ(condition_choices(), "reactive, random, stasis, stasis+noise, stasis+cyclic, "
                                 "stasis+recurrence, progress+recovery, progress+random-turn, "
                                 "reward-timeout, levy or "
                                 "avoid-past");
  // The paper's experiment, what reproduce and ExperimentConfig run by default, is its five.
  std::vector<std::string> paper;
  for (const Condition c : paper_conditions()) paper.emplace_back(c.name());
  EXPECT_EQ(paper, (std::vector<std::string>{"reactive", "random", "stasis", "stasis+noise",
                                             "stasis+cyclic"}));
  EXPECT_EQ(ExperimentConfig{}.conditions, paper_conditions());
  EXPECT_FALSE(testing::condition("stasis+recurrence").def().paper);
  for (const ConditionDef& d : condition_table()) {
    // The paper's rows are its gated injection; the others stasis+recurrence (gated injection
    // with the recurrence detector) or an escape strategy, each run by name.
    EXPECT_EQ(d.strategy == Strategy::gated_injection, d.paper.has_value() || d.gate_recurrence)
        << d.name;
    if (d.paper) {
      EXPECT_EQ(d.label, d.name);
    }
    // Only the stasis+cyclic agent's trial is drawn against time.
    EXPECT_EQ(d.timeline, d.name == "stasis+cyclic") << d.name;
  }
  EXPECT_EQ(testing::condition("progress+recovery").def().strategy, Strategy::progress_recovery);
  EXPECT_EQ(testing::condition("reward-timeout").def().strategy, Strategy::reward_timeout);
  EXPECT_TRUE(testing::condition("reward-timeout").def().inject);  // the gate it opens
  EXPECT_EQ(testing::condition("levy").def().strategy, Strategy::levy);
  EXPECT_EQ(testing::condition("avoid-past").def().strategy, Strategy::avoid_past);
  // The one that is given position says so wherever its label is shown.
  EXPECT_NE(testing::condition("avoid-past").def().label.find("given position"),
            std::string::npos);
  EXPECT_EQ(strategy_name(Strategy::progress_recovery), "progress-recovery");
  EXPECT_EQ(strategy_name(Strategy::avoid_past), "avoid-past");
}

// The seed slots are the conditions' places in the table, as they always were: every trial
// keeps its seed (the golden files pin the paper's trials themselves).
TEST(Conditions, EachConditionKeepsItsSeedSlot) {
  const std::vector<Condition> all = paper_conditions();
  ASSERT_EQ(all.size(), 5u);
  for (std::size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(all[i].index(), i);
    EXPECT_EQ(all[i].def().stream, i) << all[i].name();
    EXPECT_EQ(trial_seed(7, all[i], 3), derive_seed(7, i, 3)) << all[i].name();
  }
  // The rows added after them keep theirs too: stasis+recurrence slot 9, the escape strategies
  // 5 to 8 (the tests' added rows, on the paper's five alone, take 5 and up).
  const Condition recurrence = testing::condition("stasis+recurrence");
  EXPECT_EQ(recurrence.index(), 5u);
  EXPECT_EQ(trial_seed(7, recurrence, 3), derive_seed(7, 9, 3));
  EXPECT_EQ(trial_seed(7, testing::condition("progress+recovery"), 3), derive_seed(7, 5, 3));
  EXPECT_EQ(trial_seed(7, testing::condition("avoid-past"), 3), derive_seed(7, 8, 3));
}

TEST(Conditions, AStrategyWithAClockOrADrawIsNeverAFixedPoint) {
  for (const Strategy st : {Strategy::progress_recovery, Strategy::progress_random_turn,
                            Strategy::reward_timeout, Strategy::levy, Strategy::avoid_past})
    EXPECT_FALSE(ConditionDef{.strategy = st}.deterministic()) << strategy_name(st);
  const auto error_with = [](ConditionDef extra) {
    std::vector<ConditionDef> table(condition_table().begin(), condition_table().end());
    table.push_back(extra);
    return condition_table_error(table);
  };
  EXPECT_EQ(error_with({.name = "t", .label = "t", .strategy = Strategy::reward_timeout,
                        .stream = 20}),
            "condition table, row 11 (t): strategy: reward-timeout sets the gate of the row's "
            "injection: expected inject and no gate_* flag");
}

TEST(Conditions, BehaviourFlagsAreThePapers) {
  const ConditionDef& reactive = testing::condition("reactive").def();
  EXPECT_FALSE(reactive.inject || reactive.motor_noise || reactive.gate_fixed ||
               reactive.gate_stasis || reactive.gate_cyclic);
  const ConditionDef& random = testing::condition("random").def();
  EXPECT_TRUE(random.gate_fixed && random.inject);
  EXPECT_FALSE(random.gate_stasis || random.gate_cyclic || random.motor_noise);
  const ConditionDef& stasis = testing::condition("stasis").def();
  EXPECT_TRUE(stasis.gate_stasis && stasis.inject);
  EXPECT_FALSE(stasis.gate_fixed || stasis.gate_cyclic || stasis.motor_noise);
  const ConditionDef& noise = testing::condition("stasis+noise").def();
  EXPECT_TRUE(noise.gate_stasis && noise.inject && noise.motor_noise);
  EXPECT_FALSE(noise.gate_fixed || noise.gate_cyclic);
  const ConditionDef& cyclic = testing::condition("stasis+cyclic").def();
  EXPECT_TRUE(cyclic.gate_stasis && cyclic.gate_cyclic && cyclic.inject);
  EXPECT_FALSE(cyclic.gate_fixed || cyclic.motor_noise);
  const ConditionDef& recurrence = testing::condition("stasis+recurrence").def();
  EXPECT_TRUE(recurrence.gate_stasis && recurrence.gate_recurrence && recurrence.inject);
  EXPECT_FALSE(recurrence.gate_fixed || recurrence.gate_cyclic || recurrence.motor_noise);
  for (const ConditionDef& d : condition_table())
    EXPECT_EQ(d.gate_recurrence, d.name == "stasis+recurrence") << d.name;
  // Only the reactive agent draws nothing and never opens its gate.
  for (const Condition c : all_conditions())
    EXPECT_EQ(c.deterministic(), c.name() == "reactive") << c.name();
  EXPECT_TRUE(ConditionDef{}.deterministic());
  EXPECT_FALSE(ConditionDef{.inject = true}.deterministic());
  EXPECT_FALSE(ConditionDef{.motor_noise = true}.deterministic());
  EXPECT_FALSE(ConditionDef{.gate_fixed = true}.deterministic());
  EXPECT_FALSE(ConditionDef{.gate_recurrence = true}.deterministic());
}

// The paper's Table 1 (and its text for the reactive agent), the one copy in the sources.
TEST(Conditions, PaperRowsAreTable1) {
  struct Expected {
    const char* name;
    int found_all;
    std::optional<double> mean, sd;
  };
  for (const Expected& e : {Expected{"reactive", 0, std::nullopt, std::nullopt},
                            Expected{"random", 100, 25868, 12999},
                            Expected{"stasis", 90, 15074, 9476},
                            Expected{"stasis+noise", 100, 18505, 13869},
                            Expected{"stasis+cyclic", 100, 15438, 8587}}) {
    const std::optional<PaperRow>& p = testing::condition(e.name).def().paper;
    ASSERT_TRUE(p) << e.name;
    EXPECT_EQ(p->trials, 100) << e.name;
    EXPECT_EQ(p->found_all, e.found_all) << e.name;
    EXPECT_EQ(p->mean, e.mean) << e.name;
    EXPECT_EQ(p->sd, e.sd) << e.name;
    EXPECT_EQ(p->note.empty(), e.mean.has_value()) << e.name;
  }
}

TEST(Conditions, NamesParseToTheirRows) {
  for (const Condition c : all_conditions()) EXPECT_EQ(parse_condition(c.name()), c);
  EXPECT_EQ(parse_condition("stasis+cyclic")->index(), 4u);
  EXPECT_FALSE(parse_condition("Stasis"));
  EXPECT_FALSE(parse_condition("stasis_cyclic"));
  EXPECT_FALSE(parse_condition(""));
  EXPECT_EQ(Condition(), Condition::at(0));
  EXPECT_EQ(parse_condition("stasis+recurrence")->index(), 5u);
  EXPECT_THROW(Condition::at(11), std::out_of_range);
}

// Each check names the row and the field.
TEST(Conditions, TableChecksNameTheRowAndField) {
  const auto error_with = [](ConditionDef extra) {
    std::vector<ConditionDef> table = paper_rows();
    table.push_back(extra);
    return condition_table_error(table);
  };
  const ConditionDef ok{.name = "new", .label = "new", .colour = 0x123456, .stream = 20};
  EXPECT_EQ(error_with(ok), "");
  ConditionDef d = ok;
  d.name = "stasis";
  EXPECT_EQ(error_with(d), "condition table, row 5 (stasis): name: already an earlier row's");
  d = ok;
  d.stream = 4;
  EXPECT_EQ(error_with(d), "condition table, row 5 (new): stream: already an earlier row's");
  for (const char* bad : {"", "New", "a,b", "a b", "a/b"}) {
    d = ok;
    d.name = bad;
    EXPECT_NE(error_with(d).find("row 5"), std::string::npos) << bad;
    EXPECT_NE(error_with(d).find("name: expected lower-case letters"), std::string::npos) << bad;
  }
  d = ok;
  d.label = "";
  EXPECT_EQ(error_with(d), "condition table, row 5 (new): label: expected text");
  d = ok;
  d.colour = 0x1000000;
  EXPECT_EQ(error_with(d), "condition table, row 5 (new): colour: expected 0xRRGGBB");
  d = ok;
  d.colour = 0xD55E00;  // stasis+cyclic's
  EXPECT_EQ(error_with(d), "condition table, row 5 (new): colour: already an earlier row's (the "
                           "figures tell the rows apart by it)");
  d = ok;
  d.gate_fixed = d.gate_stasis = true;
  EXPECT_EQ(error_with(d),
            "condition table, row 5 (new): gate: fixed or from the detectors, not both");
  d = ok;
  d.gate_cyclic = true;
  EXPECT_EQ(error_with(d), "condition table, row 5 (new): gate: the cyclic level feeds the gate "
                           "only with the stasis level");
  d = ok;
  d.gate_recurrence = true;
  EXPECT_EQ(error_with(d),
            "condition table, row 5 (new): gate: the recurrence level feeds the "
            "gate only with the stasis level");
  d.gate_stasis = true;
  EXPECT_EQ(error_with(d), "");
  d.gate_cyclic = true;
  EXPECT_EQ(error_with(d),
            "condition table, row 5 (new): gate: the cyclic or the recurrence level, not both");
  d.gate_cyclic = false;
  d.gate_fixed = true;
  EXPECT_EQ(error_with(d),
            "condition table, row 5 (new): gate: fixed or from the detectors, not both");
  d = ok;
  d.paper = PaperRow{.trials = 100, .found_all = 101};
  EXPECT_EQ(error_with(d),
            "condition table, row 5 (new): paper: expected 0 <= found_all <= trials, trials >= 1");
  EXPECT_EQ(condition_table_error({}), "condition table, row 0: the table has no rows");
}

TEST(Conditions, AnOverrideIsCheckedAndUndone) {
  const std::vector<ConditionDef> bad = {ConditionDef{.name = "a", .label = "a"},
                                         ConditionDef{.name = "b", .label = "b"}};  // streams 0
  EXPECT_THROW(ConditionTableOverride{bad}, std::invalid_argument);
  EXPECT_EQ(condition_table().size(), 11u);
  const std::vector<ConditionDef> one = {ConditionDef{.name = "only", .label = "only"}};
  {
    const ConditionTableOverride scoped(one);
    EXPECT_EQ(names(), std::vector<std::string>{"only"});
    EXPECT_EQ(condition_choices(), "only");
  }
  EXPECT_EQ(condition_table().size(), 11u);
}

// The paper's five (the built-in rows with a paper row) and two more rows, each added as one
// ConditionDef: a twin of stasis+cyclic in a seed slot of its own, drawn against time too, and a
// combination no built-in row has (both detectors and motor noise). Nothing else in unstuck is
// told about them.
class AddedRows : public ::testing::Test {
 protected:
  static std::vector<ConditionDef> table() {
    std::vector<ConditionDef> t = paper_rows();
    t.push_back({.name = "twin", .label = "stasis+cyclic twin", .colour = 0x0072B2,
                 .gate_stasis = true, .gate_cyclic = true, .inject = true, .stream = 9,
                 .timeline = true});
    t.push_back({.name = "cyclic+noise", .label = "stasis+cyclic+noise", .colour = 0xCC79A7,
                 .dashed = true, .gate_stasis = true, .gate_cyclic = true, .inject = true,
                 .motor_noise = true, .stream = 5});
    return t;
  }
  static ExperimentConfig config(int lanes) {
    ExperimentConfig c;
    c.conditions = all_conditions();  // every condition of the table
    c.trials = 4;
    c.seed = 3;
    c.max_steps = 4000;
    c.threads = 2;
    c.lanes = lanes;
    return c;
  }

  const std::vector<ConditionDef> table_ = table();
  const ConditionTableOverride scoped_{table_};
  const ForagerModel model_{paper_scenario()};
};

TEST_F(AddedRows, EveryListOfConditionsHasThem) {
  EXPECT_EQ(all_conditions().size(), 7u);
  EXPECT_EQ(config(1).conditions, all_conditions());
  EXPECT_EQ(ExperimentConfig{}.conditions.size(), 5u);  // by default, the rows with a paper row
  ASSERT_TRUE(parse_condition("twin"));
  EXPECT_EQ(parse_condition("cyclic+noise")->index(), 6u);
  EXPECT_EQ(condition_choices(),
            "reactive, random, stasis, stasis+noise, stasis+cyclic, twin or cyclic+noise");
  const nlohmann::ordered_json table = conditions_to_json()["conditions"];
  ASSERT_EQ(table.size(), 7u);
  EXPECT_EQ(table[5]["name"], "twin");
  EXPECT_EQ(table[5]["colour"], "#0072b2");
  EXPECT_EQ(table[5]["stream"], 9);
  EXPECT_TRUE(table[5]["paper"].is_null());
  EXPECT_EQ(table[6]["motor_noise"], true);
}

// The rows run at every lane width with the same bits, a row's trials come from its own seed
// slot, and its behaviour is its flags: the twin's trials are stasis+cyclic's trials from the
// twin's seeds.
TEST_F(AddedRows, TheyRunAtEveryLaneWidthFromTheirOwnSeeds) {
  const ExperimentResult one = run_experiment(model_, config(1));
  ASSERT_EQ(one.conditions.size(), 7u);
  for (const int lanes : {4, 8}) {
    const ExperimentResult wide = run_experiment(model_, config(lanes));
    for (std::size_t c = 0; c < 7; ++c)
      EXPECT_EQ(wide.conditions[c].runs, one.conditions[c].runs)
          << lanes << " lanes, " << one.conditions[c].condition.name();
  }
  const ConditionResult& twin = one.conditions[5];
  const ConditionResult& noise = one.conditions[6];
  EXPECT_EQ(twin.condition.name(), "twin");
  for (int k = 0; k < 4; ++k) {
    const std::uint64_t seed = derive_seed(3, 9, static_cast<std::uint64_t>(k));
    EXPECT_EQ(twin.runs[static_cast<std::size_t>(k)],
              run_trial(model_, testing::condition("stasis+cyclic"), seed, 4000))
        << "trial " << k;
    EXPECT_EQ(noise.runs[static_cast<std::size_t>(k)].seed,
              derive_seed(3, 5, static_cast<std::uint64_t>(k)));
  }
  // Motor noise draws two more numbers a step: its trials part from stasis+cyclic's.
  Condition noisy = *parse_condition("cyclic+noise");
  ForagerState a = model_.make_state(derive_seed(3, 5, 0)), b = a;
  for (int k = 0; k < 50; ++k) {
    model_.step(noisy, a);
    model_.step(testing::condition("stasis+cyclic"), b);
  }
  EXPECT_NE(a.position, b.position);
}

TEST_F(AddedRows, ResultsAndTheJournalNameThem) {
  ExperimentConfig c = config(0);
  c.max_steps = 500;
  c.trials = 2;
  const ExperimentResult r = run_experiment(model_, c);
  const nlohmann::ordered_json doc = results_to_json(r, "unstuck reproduce", 0);
  ASSERT_EQ(doc["conditions"].size(), 7u);
  EXPECT_EQ(doc["conditions"][5]["name"], "twin");
  EXPECT_TRUE(doc["conditions"][5]["paper"].is_null());
  EXPECT_EQ(doc["conditions"][6]["name"], "cyclic+noise");
  EXPECT_EQ(doc["comparisons"].size(), 21u);  // every pair of 7
  EXPECT_EQ(doc["comparisons"][20]["a"], "twin");
  EXPECT_EQ(doc["comparisons"][20]["b"], "cyclic+noise");

  const auto dir = testing::scratch_dir("conditions_journal");
  const JournalHeader h = journal_header(c, 0x1234);
  {
    JournalWriter w = JournalWriter::create(dir / kJournalName, h);
    w.append(6, 1, r.conditions[6].runs[1]);
  }
  const JournalContents j = read_journal(dir / kJournalName);
  EXPECT_EQ(j.header, h);
  EXPECT_EQ(j.at(6, 1), r.conditions[6].runs[1]);
}

TEST_F(AddedRows, TheFiguresAndTheReportShowThem) {
  ExperimentConfig c = config(0);
  c.trials = 2;
  c.max_steps = 800;
  const ExperimentResult r = run_experiment(model_, c);
  std::set<std::string> ids;
  std::string twin_caption, noise_caption, twin_timeline_title;
  render::testing::for_each_recorded_figure(model_, r, [&](const render::FigureSpec& f) {
    ids.insert(f.id);
    if (f.id == "path-twin") twin_caption = f.caption;
    if (f.id == "path-cyclic+noise") noise_caption = f.caption;
    if (f.id == "timeline-twin") twin_timeline_title = f.title;
  });
  for (const char* id : {"path-twin", "path-cyclic+noise", "timeline-twin",
                         "timeline-stasis+cyclic", "times"})
    EXPECT_EQ(ids.count(id), 1u) << id;
  EXPECT_EQ(ids.count("timeline-cyclic+noise"), 0u);
  EXPECT_NE(twin_caption.find("Typical stasis+cyclic twin trial"), std::string::npos)
      << twin_caption;
  EXPECT_NE(twin_caption.find("The stasis and cycle detectors together open the gate."),
            std::string::npos);
  EXPECT_NE(noise_caption.find("The stasis and cycle detectors together open the gate; in "
                               "addition, motor noise in [-0.05, 0.05]"),
            std::string::npos)
      << noise_caption;
  EXPECT_EQ(twin_timeline_title, "Detectors, gate and sensors over time (stasis+cyclic twin)");
  const render::Rgb colour = render::condition_colour(*parse_condition("cyclic+noise"));
  EXPECT_EQ(colour.r, render::okabe_ito::reddish_purple.r);
  EXPECT_EQ(colour.b, render::okabe_ito::reddish_purple.b);
  EXPECT_TRUE(render::condition_dashed(*parse_condition("cyclic+noise")));

  render::ReportInputs in;
  in.command = "unstuck reproduce";
  const std::string html = render::report_html(r, in);
  EXPECT_NE(html.find("<td class=\"name\">stasis+cyclic twin</td>"), std::string::npos);
  EXPECT_NE(html.find("<li><strong>stasis+cyclic+noise</strong>: The stasis and cycle "
                      "detectors together open the gate; in addition, motor noise"),
            std::string::npos);
  EXPECT_NE(html.find("The paper did not run stasis+cyclic twin, stasis+cyclic+noise."),
            std::string::npos);
}

// The captions' description of each built-in condition, from its flags.
TEST(Conditions, NotesDescribeTheFlags) {
  const ConditionParams p = paper_scenario().conditions;
  EXPECT_EQ(render::condition_note(testing::condition("reactive").def(), p),
            "Chemotaxis only: no random current reaches the motors.");
  EXPECT_EQ(render::condition_note(testing::condition("random").def(), p),
            "Uniform random current in [-1, 1] into LMI and RMI at every step, through synapses "
            "of fixed weight 9: the whole path is driven by injection.");
  EXPECT_EQ(render::condition_note(testing::condition("stasis").def(), p),
            "The stasis detector alone opens the gate on the random current.");
  EXPECT_EQ(render::condition_note(testing::condition("stasis+noise").def(), p),
            "The stasis detector opens the gate; in addition, motor noise in [-0.05, 0.05] "
            "reaches the motors at every step (not shown by colour).");
  EXPECT_EQ(render::condition_note(testing::condition("stasis+cyclic").def(), p),
            "The stasis and cycle detectors together open the gate.");
  EXPECT_EQ(render::condition_note(testing::condition("stasis+recurrence").def(), p),
            "The stasis and recurrence detectors together open the gate.");
}

}  // namespace
}  // namespace unstuck
