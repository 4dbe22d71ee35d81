#include "figure_set.hpp"

#include <algorithm>
#include <cstdio>
#include <memory>

#include "arena_figure.hpp"
#include "condition_text.hpp"
#include "timeline_figure.hpp"
#include "times_figure.hpp"
#include "unstuck/trial.hpp"

namespace unstuck::render {

namespace {

// The trials a condition's figures draw: its typical trial (none if it ran no step), and where
// that found all food but some trials did not, the first that failed (else -1).
struct ChosenTrials {
  int typical = -1, failed = -1;
};

ChosenTrials chosen_trials(const ConditionResult& c) {
  ChosenTrials chosen;
  const int trial = typical_trial(c);
  if (trial >= static_cast<int>(c.runs.size()) || c.runs[trial].steps == 0) return chosen;
  chosen.typical = trial;
  const int n = static_cast<int>(c.runs.size());
  if (c.runs[trial].found_all && c.found_all < n) {
    for (int i = 0; i < n; ++i) {
      const TrialResult& t = c.runs[i];
      if (t.found_all || t.steps == 0) continue;
      chosen.failed = i;
      break;
    }
  }
  return chosen;
}

}  // namespace

int typical_trial(const ConditionResult& result) {
  std::vector<std::pair<long long, int>> found;
  for (std::size_t i = 0; i < result.runs.size(); ++i)
    if (result.runs[i].found_all) found.emplace_back(result.runs[i].steps, static_cast<int>(i));
  if (!found.empty() && 2 * found.size() >= result.runs.size()) {
    std::sort(found.begin(), found.end());
    return found[(found.size() - 1) / 2].second;
  }
  std::vector<std::pair<Failure, int>> first_and_count;  // failure -> count, in order seen
  std::vector<int> first_trial;
  for (std::size_t i = 0; i < result.runs.size(); ++i) {
    const TrialResult& r = result.runs[i];
    if (r.found_all || r.steps == 0) continue;
    std::size_t k = 0;
    while (k < first_and_count.size() && first_and_count[k].first != r.failure) ++k;
    if (k == first_and_count.size()) {
      first_and_count.push_back({r.failure, 0});
      first_trial.push_back(static_cast<int>(i));
    }
    ++first_and_count[k].second;
  }
  if (first_and_count.empty()) return 0;
  std::size_t best = 0;
  for (std::size_t k = 1; k < first_and_count.size(); ++k)
    if (first_and_count[k].second > first_and_count[best].second) best = k;
  return first_trial[best];
}

std::vector<FigureTrial> experiment_figure_trials(const ExperimentResult& result) {
  std::vector<FigureTrial> trials;
  for (const ConditionResult& c : result.conditions) {
    const ChosenTrials chosen = chosen_trials(c);
    if (chosen.typical < 0) continue;
    for (const int i : {chosen.typical, chosen.failed}) {
      if (i < 0) continue;
      trials.push_back({c.condition, i, result.config.seed, result.config.starts,
                        c.runs[i].steps,
                        i == chosen.typical && c.condition.def().timeline});
    }
  }
  return trials;
}

RecordedFigureTrial prepare_figure_trial(const ForagerModel& model, const FigureTrial& trial,
                                         PathRecord record) {
  RecordedFigureTrial r{std::move(record), {}};
  r.path = prepare_path_drawing(arena_frame(model.scenario()), model.scenario(), r.record);
  if (!trial.timeline) std::vector<PathSample>().swap(r.record.samples);
  return r;
}

FigureSpec path_figure(const ForagerModel& model, const PathDrawing& path, std::string id,
                       std::string title, std::string caption) {
  const ArenaLayout layout = arena_layout(model.scenario(), caption);
  FigureSpec f{std::move(id), std::move(title), std::move(caption), layout.width, layout.height,
               {}};
  f.draw = [&model, &path, layout, title = f.title, caption = f.caption](cairo_t* cr, double,
                                                                        double) {
    draw_path_figure(cr, layout, model, path, title, caption);
  };
  return f;
}

FigureSpec path_figure(const ForagerModel& model, const PathRecord& record, std::string id,
                       std::string title, std::string caption) {
  // The drawing is prepared here (no Cairo calls) and owned by the figure's draw function.
  auto path = std::make_shared<const PathDrawing>(
      prepare_path_drawing(arena_frame(model.scenario()), model.scenario(), record));
  FigureSpec f =
      path_figure(model, *path, std::move(id), std::move(title), std::move(caption));
  f.draw = [path, draw = std::move(f.draw)](cairo_t* cr, double w, double h) { draw(cr, w, h); };
  return f;
}

std::string outcome_text(const PathRecord& record, const TrialResult& r, long long max_steps) {
  // The food patches, decoys aside: those eaten and those left at the end.
  const int patches = record.samples.empty() ? static_cast<int>(record.final_patches.size())
                                             : r.patches_eaten + record.samples.back().patches_left;
  if (r.found_all)
    return "It found all " + std::to_string(patches) + " patches in " + with_commas(r.steps) +
           " steps.";
  std::string s = "It ate " + std::to_string(r.patches_eaten) + " of " + std::to_string(patches) +
                  " patches";
  if (r.failure == Failure::numerical)
    return s + " before its state became non-finite at step " + with_commas(r.fault_step) + ".";
  s += " and was cut off at the step limit of " + with_commas(max_steps) + " steps";
  return s + " (failure: " + std::string(failure_name(r.failure)) + ").";
}

void for_each_experiment_figure(const ForagerModel& model, const ExperimentResult& result,
                                const std::function<void(const FigureSpec&)>& emit,
                                const FigureTrialSource& trials) {
  const Scenario& s = model.scenario();
  const ExperimentConfig& cfg = result.config;
  std::size_t next_trial = 0;  // into experiment_figure_trials(result)
  {
    const Condition first =
        result.conditions.empty() ? Condition() : result.conditions.front().condition;
    const std::uint64_t seed = start_seed(cfg.seed, first, 0, cfg.starts);
    const std::optional<ForagerState> agent =
        make_trial_state(model, cfg.seed, first, 0, cfg.starts);
    char size[120];
    std::snprintf(size, sizeof size, "%g x %g length units", s.arena.width, s.arena.height);
    const std::string title = "The arena (the paper's Figure 2)";
    const std::string caption =
        std::string("The default arena, ") + size + ", drawn to scale. Barriers (black) block "
        "motion but not chemicals; each patch's radius grows with the square root of its size "
        "p; the shading is the chemical field (log scale) the chemosensors read. The agent is "
        "drawn at the start of " + std::string(first.def().label) + " trial 0 (start seed " +
        std::to_string(seed) + "), with its heading and its two chemosensors.";
    const ArenaLayout layout = arena_layout(s, caption);
    emit({"arena", title, caption, layout.width, layout.height,
          [&model, layout, agent, title, caption](cairo_t* cr, double, double) {
            draw_arena_figure(cr, layout, model, agent, title, caption);
          }});
  }
  // With shared starts a trial is replayed with --starts shared, so the captions say so.
  const std::string shared_note =
      cfg.starts == Starts::shared ? " (shared starts: trial k of every condition starts alike)"
                                   : "";
  for (const ConditionResult& c : result.conditions) {
    const ChosenTrials chosen = chosen_trials(c);
    if (chosen.typical < 0) continue;
    const int trial = chosen.typical;
    const std::uint64_t seed = trial_seed(cfg.seed, c.condition, trial);
    const RecordedFigureTrial typical = trials(next_trial++);
    const PathRecord& record = typical.record;
    const ConditionDef& def = c.condition.def();
    const std::string name(def.name), label(def.label);
    const int n = static_cast<int>(c.runs.size());
    std::string why;
    if (c.runs[trial].found_all) {
      why = "the median time among the " + std::to_string(c.found_all) + " of " +
            std::to_string(n) + " trials that found all food";
    } else {
      int same = 0;
      for (const TrialResult& t : c.runs) same += !t.found_all && t.failure == c.runs[trial].failure;
      why = std::to_string(n - c.found_all) + " of " + std::to_string(n) +
            " trials did not find all food; this is the first of the " + std::to_string(same) +
            " that failed by " + std::string(failure_name(c.runs[trial].failure));
    }
    const std::string caption = "Typical " + label + " trial: trial " + std::to_string(trial) +
                                " (" + why +
                                "), experiment seed " + std::to_string(cfg.seed) +
                                ", trial seed " + std::to_string(seed) + shared_note + ". " +
                                outcome_text(record, c.runs[trial], cfg.max_steps) + " " +
                                condition_note(def, s.conditions);
    emit(path_figure(model, typical.path, "path-" + name, "Path of a typical " + label + " trial",
                     caption));
    // Where most trials found all food but some did not, the way they failed is shown too
    // (the paper's stasis agent looping round a patch for ever).
    if (chosen.failed >= 0) {
      const int fail = chosen.failed;
      int same = 0;
      for (const TrialResult& t : c.runs)
        same += !t.found_all && t.steps > 0 && t.failure == c.runs[fail].failure;
      const std::uint64_t fseed = trial_seed(cfg.seed, c.condition, fail);
      const RecordedFigureTrial failed = trials(next_trial++);
      const std::string fcap =
          "A failed " + label + " trial: trial " + std::to_string(fail) + ", the first of the " +
          std::to_string(n - c.found_all) + " of " + std::to_string(n) +
          " that did not find all food (" + std::to_string(same) + " of them by " +
          std::string(failure_name(c.runs[fail].failure)) + "), experiment seed " +
          std::to_string(cfg.seed) + ", trial seed " + std::to_string(fseed) + shared_note + ". " +
          outcome_text(failed.record, c.runs[fail], cfg.max_steps) + " " +
          condition_note(def, s.conditions);
      emit(path_figure(model, failed.path, "path-" + name + "-failure",
                       "Path of a failed " + label + " trial", fcap));
    }
    if (def.timeline) {
      // What the detectors that feed this condition's gate do, as the plot shows it.
      std::string how;
      if (def.gate_stasis)
        how += " When the sensory integrators stop changing and no food is tasted, the stasis "
               "level rises; above the threshold it opens the gate and random current drives the "
               "motors, until the chemical input changes again.";
      if (def.gate_cyclic)
        how += " When sensor events recur at regular intervals (a loop), the cyclic level rises "
               "and opens the gate too.";
      if (def.gate_recurrence)
        how +=
            " When the sensors keep returning to states they left some time ago (a loop, "
            "regular or not), the recurrence level rises and opens the gate too.";
      const std::string tcap = "The internal state of the " + label + " trial drawn in path-" +
                               name + " (trial " + std::to_string(trial) + ", trial seed " +
                               std::to_string(seed) + ")." + how +
                               " Numbers mark the steps at which patches were eaten up.";
      const std::string ttitle = "Detectors, gate and sensors over time (" + label + ")";
      const GateParams gate = s.detectors.gate;
      const double dt = s.dt;
      emit({"timeline-" + name, ttitle, tcap, kTimelineWidth, kTimelineHeight,
            [&record, gate, dt, ttitle, tcap](cairo_t* cr, double w, double h) {
              draw_timeline_figure(cr, w, h, record, gate, dt, ttitle, tcap);
            }});
    }
  }
  const std::string title = "Steps to find all food, per condition";
  const std::string caption =
      "Left: each point is a trial that found all food; triangles are trials cut off at the "
      "step limit; boxes span the quartiles of the trials that found all. Right: Kaplan-Meier "
      "curves of the fraction of trials still searching; + marks trials censored at the step "
      "limit. " + std::to_string(cfg.trials) + " trials per condition, seed " +
      std::to_string(cfg.seed) + ".";
  emit({"times", title, caption, kTimesWidth, kTimesHeight,
        [&result, title, caption](cairo_t* cr, double w, double h) {
          draw_times_figure(cr, w, h, result, title, caption);
        }});
}

}  // namespace unstuck::render
