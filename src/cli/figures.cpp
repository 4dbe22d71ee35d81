#include "figures.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <future>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>
#include <vector>

#include "atomic_file.hpp"
#include "figure_set.hpp"
#include "output_paths.hpp"
#include "report.hpp"
#include "scenario_toml.hpp"
#include "timeline_figure.hpp"
#include "view.hpp"
#include "unstuck/error.hpp"
#include "unstuck/trial.hpp"

namespace unstuck::cli {

namespace {

constexpr double kPngScale = 2.0;  // pixels per point: sharp on HiDPI screens

void write_figure(const render::FigureSpec& f, const std::filesystem::path& path) {
  const auto format = render::format_for_path(path);
  write_file_atomically(path, render::render(*format, f.draw, f.width, f.height, kPngScale));
}

// Worker threads taking tasks first in, first out; a task's result or exception comes back
// through its future. Without workers, run() runs the task at once on the calling thread.
// Destroying the pool drops the tasks not started and waits for those running.
class TaskPool {
 public:
  explicit TaskPool(unsigned workers) {
    for (unsigned i = 0; i < workers; ++i) workers_.emplace_back([this] { work(); });
  }
  ~TaskPool() {
    std::deque<std::function<void()>> dropped;
    {
      std::lock_guard lock(mutex_);
      stopping_ = true;
      dropped.swap(queue_);
    }
    ready_.notify_all();
    for (std::thread& w : workers_) w.join();
  }
  TaskPool(const TaskPool&) = delete;
  TaskPool& operator=(const TaskPool&) = delete;

  template <class F>
  auto run(F f) -> std::future<decltype(f())> {
    auto task = std::make_shared<std::packaged_task<decltype(f())()>>(std::move(f));
    auto future = task->get_future();
    if (workers_.empty()) {
      (*task)();
      return future;
    }
    {
      std::lock_guard lock(mutex_);
      queue_.emplace_back([task] { (*task)(); });
    }
    ready_.notify_one();
    return future;
  }

 private:
  void work() {
    for (;;) {
      std::function<void()> task;
      {
        std::unique_lock lock(mutex_);
        ready_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
        if (stopping_) return;
        task = std::move(queue_.front());
        queue_.pop_front();
      }
      task();
    }
  }

  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<std::function<void()>> queue_;
  bool stopping_ = false;
  std::vector<std::thread> workers_;
};

// A figure drawn, on its way to its files and the report.
struct DrawnFigure {
  std::string id, title, caption;
  double width = 0;
  std::string svg;
  bool svg_written = false;
  std::future<std::string> png;
};

}  // namespace

void check_figure_path(const std::string& path, const std::string& flag) {
  if (!render::format_for_path(path))
    throw InvalidInput(flag + ": '" + path +
                       "': unknown figure format (expected a file name ending in .svg or .png)");
}

RecordedPathAndReplay record_path_and_replay(const ForagerModel& model, Condition condition,
                                             std::uint64_t seed, int trial, Starts starts,
                                             long long max_steps, const std::string& flags,
                                             long long expected_steps) {
  render::PathRecorder path(model, make_trial_state(model, seed, condition, trial, starts));
  path.reserve(static_cast<std::size_t>(std::max(expected_steps, 0LL)) + 1);
  const StepObserver also{1, &path, [](void* recorder, const ForagerState& s) {
                            (*static_cast<render::PathRecorder*>(recorder))(s);
                          }};
  render::ReplayTrial replay =
      render::record_replay(model, condition, seed, trial, starts, max_steps, flags, also);
  return {path.take(), std::move(replay)};
}

namespace {

// A drawn trial run again once, recorded twice: its figure's path, ready to draw, and its
// replay page. Touches no Cairo state, so it may run on any thread.
struct RecordedTrial {
  render::RecordedFigureTrial figure;
  std::string replay;
};

RecordedTrial record_figure_and_replay(const ForagerModel& model, const ExperimentResult& result,
                                       const ExperimentReplay& replay, const std::string& flags) {
  const render::FigureTrial& t = replay.trial;
  RecordedPathAndReplay r = record_path_and_replay(model, t.condition, t.experiment_seed, t.trial,
                                                   t.starts, result.config.max_steps, flags,
                                                   t.steps);
  std::string page = replay_page_html(model, std::move(r.replay), "scenario.toml (the run's)",
                                      replay.command);
  return {render::prepare_figure_trial(model, t, std::move(r.path)), std::move(page)};
}

}  // namespace

void write_figures_and_report(const ForagerModel& model, const ExperimentResult& result,
                              const std::filesystem::path& out, const std::string& command_line,
                              const std::string& scenario_label, int threads) {
  const std::filesystem::path dir = out / "figures";
  std::filesystem::create_directories(dir);
  render::ReportInputs report;
  report.command = command_line;
  report.scenario = scenario_label;
  report.conditions = model.scenario().conditions;
  if (!result.complete)
    report.notes.push_back("The run was stopped early; the figures show the trials that ran.");

  // Cairo numbers the surfaces of the whole process in one sequence, and an SVG carries those
  // numbers (id="surface42"): for the same bytes as drawn one after the other, everything that
  // measures text or draws happens here, on this thread, in the figures' order. The workers
  // re-run the recorded trials (and prepare their paths) ahead of it, and encode the PNGs
  // behind it; files are written in the figures' order as their PNGs are ready. A replay page
  // is text alone, made on any thread.
  // The drawn trials' replays (docs/viewer.md), each linked from its figure, come from the
  // same re-runs and are written in order after the figures.
  const std::string replay_flags = " --scenario scenario.toml";
  const std::vector<ExperimentReplay> replays = experiment_replays(result, replay_flags);
  std::vector<std::optional<std::string>> replay_pages(replays.size());
  // --threads 1: no workers, all on this thread; more workers than tasks would only wait.
  const unsigned tasks =
      static_cast<unsigned>(replays.size() + 2 * result.conditions.size() + 2);
  const unsigned asked = threads > 0 ? static_cast<unsigned>(threads)
                                     : std::max(1u, std::thread::hardware_concurrency());
  const unsigned workers = asked <= 1 ? 0u : std::min(asked, tasks);
  std::deque<DrawnFigure> figures;
  std::size_t written = 0;  // figures whose files are written, from the first
  auto write_drawn = [&](bool wait) {
    for (; written < figures.size(); ++written) {
      DrawnFigure& f = figures[written];
      if (!f.svg_written) {
        write_file_atomically(dir / (f.id + ".svg"), f.svg);
        f.svg_written = true;
        std::string().swap(f.svg);
      }
      if (!f.png.valid()) return;  // its drawing failed
      if (!wait && f.png.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return;
      std::string png = f.png.get();
      write_file_atomically(dir / (f.id + ".png"), png);
      report.figures.push_back({f.id, f.title, f.caption, std::move(png), f.width, {}, {}});
    }
  };
  {
    TaskPool pool(workers);  // before the futures it fulfils are waited on, after what it reads
    std::vector<std::future<RecordedTrial>> recorded;
    if (workers > 0) {
      for (const ExperimentReplay& r : replays)
        recorded.push_back(pool.run([&model, &result, &r, &replay_flags] {
          return record_figure_and_replay(model, result, r, replay_flags);
        }));
    }
    const render::FigureTrialSource source = [&](std::size_t i) {
      RecordedTrial r = workers > 0
                            ? recorded.at(i).get()
                            : record_figure_and_replay(model, result, replays.at(i), replay_flags);
      replay_pages.at(i) = std::move(r.replay);
      return std::move(r.figure);
    };
    try {
      render::for_each_experiment_figure(
          model, result,
          [&](const render::FigureSpec& f) {
            figures.push_back({f.id, f.title, f.caption, f.width,
                               render::render_svg(f.draw, f.width, f.height), false, {}});
            write_drawn(false);
            const std::shared_ptr<cairo_surface_t> image(
                render::render_image(f.draw, f.width, f.height, kPngScale), cairo_surface_destroy);
            figures.back().png = pool.run([image] { return render::encode_png(image.get()); });
            write_drawn(false);
          },
          source);
      write_drawn(true);
      // Each replay page is linked from its figure.
      for (std::size_t i = 0; i < replays.size(); ++i) {
        const ExperimentReplay& r = replays[i];
        const std::filesystem::path page = out / r.page;
        std::filesystem::create_directories(page.parent_path());
        // for_each_experiment_figure asks for every trial, once, in order (figure_set.hpp).
        if (!replay_pages[i]) throw std::logic_error("figure trial " + r.id + " was never drawn");
        write_file_atomically(page, *replay_pages[i]);
        for (render::ReportFigure& f : report.figures) {
          if (f.id != r.id) continue;
          f.replay = r.page;
          f.replay_command = r.command;
        }
      }
    } catch (...) {
      // What was drawn before the failure is written, as if drawn one after the other (an
      // earlier figure's failure, found only now, replaces this one).
      write_drawn(true);
      throw;
    }
  }
  const std::filesystem::path html = out / "report.html";
  write_file_atomically(html, render::report_html(result, report));
  std::cout << "figures: " << dir.string() << " (" << report.figures.size()
            << " figures, .svg and .png)\nreport:  " << html.string() << "\n";
}

void write_trial_figure(const ForagerModel& model, Condition condition, std::uint64_t seed,
                        int trial, Starts starts, long long max_steps, const std::string& path,
                        std::ostream& report) {
  const std::uint64_t ts = trial_seed(seed, condition, trial);
  ForagerState state = make_trial_state(model, seed, condition, trial, starts);
  render::PathRecorder recorder(model, state);
  TrialResult result = run_trial(model, condition, state, max_steps, recorder);
  const render::PathRecord record = recorder.take();
  const std::string name(condition.def().label);
  const std::string caption = name + " trial " + std::to_string(trial) + ", experiment seed " +
                              std::to_string(seed) + ", trial seed " + std::to_string(ts) +
                              ". " + render::outcome_text(record, result, max_steps);
  write_figure(render::path_figure(model, record, "path", "Path of " + name + " trial " +
                                                              std::to_string(trial),
                                   caption),
               path);
  report << "figure         " << path << "\n";
}

int render_trace(const RenderOptions& opt) {
  const NamedPath inputs[] = {{"trace", opt.trace}, {"--scenario", opt.scenario}};
  const NamedPath outputs[] = {{"--figure", opt.figure}, {"--timeline", opt.timeline}};
  refuse_overlapping_paths(inputs, outputs);
  check_figure_path(opt.figure, "--figure");
  if (!opt.timeline.empty()) check_figure_path(opt.timeline, "--timeline");
  const Scenario scenario = opt.scenario.empty() ? paper_scenario() : load_scenario(opt.scenario);
  const ForagerModel model(scenario);
  const render::PathRecord record = render::read_trace(opt.trace, scenario);
  render::check_trace_fits(record, scenario, opt.trace,
                           opt.scenario.empty() ? "built-in (paper)" : opt.scenario);
  int eaten = 0;
  for (const PatchState& p : record.final_patches) eaten += p.eaten ? 1 : 0;
  const std::string caption =
      "Trace " + std::filesystem::path(opt.trace).filename().string() + ": steps " +
      std::to_string(record.first_step) + " to " + std::to_string(record.last_step()) + ", " +
      std::to_string(eaten) + " of " + std::to_string(record.final_patches.size()) +
      " patches eaten (each drop of patches_left is assigned to the uneaten patch nearest the "
      "agent). Scenario: " +
      (opt.scenario.empty() ? std::string("built-in (paper)") : opt.scenario) + ".";
  write_figure(render::path_figure(model, record, "path",
                                   "Path of " +
                                       std::filesystem::path(opt.trace).filename().string(),
                                   caption),
               opt.figure);
  std::cout << "figure: " << opt.figure << " (" << record.samples.size() << " steps from "
            << opt.trace << ")\n";
  if (!opt.timeline.empty()) {
    const std::string name = std::filesystem::path(opt.trace).filename().string();
    const std::string title = "Detectors, gate and sensors over time (" + name + ")";
    const std::string tcap = "Trace " + name + ", steps " + std::to_string(record.first_step) +
                             " to " + std::to_string(record.last_step()) +
                             ". Numbers mark the steps at which patches were eaten up.";
    const render::FigureSpec f{
        "timeline", title, tcap, render::kTimelineWidth, render::kTimelineHeight,
        [&](cairo_t* cr, double w, double h) {
          render::draw_timeline_figure(cr, w, h, record, scenario.detectors.gate, scenario.dt,
                                       title, tcap);
        }};
    write_figure(f, opt.timeline);
    std::cout << "timeline: " << opt.timeline << "\n";
  }
  return 0;
}

}  // namespace unstuck::cli
