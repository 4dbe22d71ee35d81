// The forager as Gymnasium environments, native part (unstuck._unstuck._ForagerEnvs): N copies
// of the paper's forager stepped together on SIMD lanes (policy_batch.hpp), a policy's action
// going into each step, with the observations, rewards, terminations,
// truncations and the info's pose, patches and detector levels written into arrays this object
// owns, which Python views without copying. python/unstuck/envs.py builds the single and
// the vector environment on it; their docstrings say what each value is.
#include "gym_binding.hpp"

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>

#include <algorithm>
#include <bit>
#include <type_traits>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "policy_batch.hpp"
#include "scenario_toml.hpp"
#include "unstuck/conditions.hpp"
#include "unstuck/error.hpp"
#include "unstuck/limits.hpp"
#include "unstuck/forager.hpp"
#include "unstuck/random.hpp"
#if defined(UNSTUCK_PYTHON_RENDER)
#include <cairo.h>

#include "arena_figure.hpp"
#include "path_record.hpp"
#endif

namespace nb = nanobind;
using namespace nb::literals;

namespace unstuck::python {
namespace {

// derive_seed's condition slot for the environments' episodes, apart from every condition's.
constexpr std::uint64_t kEpisodeStream = 0x67796D00ull;  // "gym"

// A field's value as a 64-bit word and back (doubles by their bits).
template <class T>
std::uint64_t to_word(const T& v) {
  if constexpr (std::is_floating_point_v<T>)
    return std::bit_cast<std::uint64_t>(v);
  else
    return static_cast<std::uint64_t>(v);
}
template <class T>
void from_word(std::uint64_t w, T& v) {
  if constexpr (std::is_floating_point_v<T>)
    v = std::bit_cast<T>(w);
  else
    v = static_cast<T>(w);
}

// The output arrays, one row per environment.
struct Outputs {
  explicit Outputs(std::size_t n)
      : obs(3 * n),
        reward(n),
        terminated(n),
        truncated(n),
        pose(3 * n),
        patches_left(n),
        stasis(n),
        cyclic(n),
        gate(n),
        steps(n),
        fault_step(n, -1) {}
  std::vector<double> obs;  // chem_left, chem_right, taste
  std::vector<double> reward;
  std::vector<std::uint8_t> terminated, truncated;
  std::vector<double> pose;  // x, y, heading
  std::vector<std::int64_t> patches_left;
  std::vector<double> stasis, cyclic, gate;
  std::vector<std::int64_t> steps;
  std::vector<std::int64_t> fault_step;  // the first step with a non-finite state, or -1
};

// The environments, on batches of `lanes` lanes (PolicyBatch): env k is lane k % lanes of batch
// k / lanes.
class Envs {
 public:
  Envs(const ForagerModel& model, std::size_t n, PolicyInput mode, Condition condition,
       long long max_steps, int lanes, BatchCode code, Outputs& out)
      : model_(model),
        n_(n),
        lanes_(lanes),
        mode_(mode),
        condition_(condition),
        max_steps_(max_steps),
        out_(out),
        base_(n),
        episode_(n, -1),
        food_(n),
        pending_(n, 0) {
    if (condition.def().gate_recurrence) model.require_recurrence();
    const std::size_t batches = (n + lanes - 1) / lanes;
    for (std::size_t b = 0; b < batches; ++b) batches_.emplace_back(model, lanes, code);
    const double amp = model.scenario().conditions.injection_amplitude;
    low_ = mode == PolicyInput::motors ? 0.0 : -amp;
    high_ = mode == PolicyInput::motors ? 1.0 : amp;
  }

  int lanes() const { return lanes_; }
  /// Env `env`'s trial as after its last step, every field (for the path of a rendering).
  void store(std::size_t env, ForagerState& state) const {
    batch(env).store(lane(env), state);
  }

  /// Env `env`'s whole state appended to `words` as 64-bit words (its trial's fields in
  /// for_each_field's order, then the episode's bookkeeping and last outputs), and read back
  /// from `words` at `at` (advanced past them): a restored env continues bit for bit.
  void save(std::size_t env, std::vector<std::uint64_t>& words) const {
    ForagerState s = model_.make_state(0);  // of the model's shape: patches, neurons, ring
    store(env, s);
    ForagerState::for_each_field([&](const Field&, const auto& v) { words.push_back(to_word(v)); },
                                 s);
    words.insert(words.end(),
                 {base_[env], to_word(episode_[env]), to_word(food_[env]), to_word(pending_[env]),
                  to_word(out_.reward[env]), to_word(out_.terminated[env]),
                  to_word(out_.truncated[env]), to_word(out_.fault_step[env])});
  }

  void restore(std::size_t env, const std::vector<std::uint64_t>& words, std::size_t& at) {
    ForagerState s = model_.make_state(0);
    std::size_t need = 8;
    ForagerState::for_each_field([&](const Field&, const auto&) { ++need; }, s);
    if (words.size() - at < need)
      throw nb::value_error("__setstate__: the state is shorter than this env's");
    ForagerState::for_each_field([&](const Field&, auto& v) { from_word(words[at++], v); }, s);
    base_[env] = words[at++];
    from_word(words[at++], episode_[env]);
    from_word(words[at++], food_[env]);
    from_word(words[at++], pending_[env]);
    from_word(words[at++], out_.reward[env]);
    from_word(words[at++], out_.terminated[env]);
    from_word(words[at++], out_.truncated[env]);
    from_word(words[at++], out_.fault_step[env]);
    batch(env).load(lane(env), condition_, s);
    observe(env, batch(env).read(lane(env)));
  }

  // A new episode of `env`: the first of seed `seed`, or the next of its seed.
  void reset(std::size_t env, std::optional<std::uint64_t> seed) {
    if (seed) {
      base_[env] = *seed;
      episode_[env] = 0;
    } else {
      ++episode_[env];
    }
    const ForagerState state = model_.make_state(
        derive_seed(base_[env], kEpisodeStream, static_cast<std::uint64_t>(episode_[env])));
    batch(env).load(lane(env), condition_, state);
    pending_[env] = 0;
    out_.reward[env] = 0.0;
    out_.terminated[env] = out_.truncated[env] = 0;
    out_.fault_step[env] = -1;
    const PolicyLane now = batch(env).read(lane(env));
    food_[env] = now.food;
    observe(env, now);
  }

  // One step of every environment: those whose episode ended at the last step start the next
  // one instead (Gymnasium's next-step autoreset), ignoring their action.
  void step(const double* actions) {
    for (std::size_t b = 0; b < batches_.size(); ++b) {
      for (int l = 0; l < lanes_; ++l) {
        const std::size_t env = b * static_cast<std::size_t>(lanes_) + static_cast<std::size_t>(l);
        const bool given = env < n_ && pending_[env] == 0;
        const double left = given ? std::clamp(actions[2 * env], low_, high_) : 0.0;
        const double right = given ? std::clamp(actions[2 * env + 1], low_, high_) : 0.0;
        batches_[b].set_input(l, mode_, given, left, right);
      }
      batches_[b].step();
    }
    for (std::size_t env = 0; env < n_; ++env) {
      if (pending_[env] != 0) {
        reset(env, std::nullopt);
        continue;
      }
      const PolicyLane now = batch(env).read(lane(env));
      out_.reward[env] = food_[env] - now.food;
      food_[env] = now.food;
      // A numerical fault ends the episode (terminated: the state is no longer a forager's),
      // never as an ordinary truncation; info's fault_step says when.
      const bool faulted = now.fault_step >= 0;
      const bool done = now.patches_left == 0 || faulted;
      const bool cut = !done && now.steps >= max_steps_;
      out_.fault_step[env] = faulted ? now.fault_step : -1;
      out_.terminated[env] = done;
      out_.truncated[env] = cut;
      pending_[env] = done || cut;
      observe(env, now);
    }
  }

 private:
  PolicyBatch& batch(std::size_t env) { return batches_[env / static_cast<std::size_t>(lanes_)]; }
  const PolicyBatch& batch(std::size_t env) const {
    return batches_[env / static_cast<std::size_t>(lanes_)];
  }
  int lane(std::size_t env) const { return static_cast<int>(env % static_cast<std::size_t>(lanes_)); }

  // The outputs of env `env` from its lane as after its last step: the observation is the
  // reading the circuit or the policy acts on in its next step.
  void observe(std::size_t env, const PolicyLane& now) {
    out_.obs[3 * env] = now.chem_left;
    out_.obs[3 * env + 1] = now.chem_right;
    out_.obs[3 * env + 2] = now.taste;
    out_.pose[3 * env] = now.x;
    out_.pose[3 * env + 1] = now.y;
    out_.pose[3 * env + 2] = now.heading;
    out_.patches_left[env] = now.patches_left;
    out_.stasis[env] = now.stasis;
    out_.cyclic[env] = now.cyclic;
    out_.gate[env] = now.gate;
    out_.steps[env] = now.steps;
  }

  const ForagerModel& model_;
  std::size_t n_;
  int lanes_;
  PolicyInput mode_;
  Condition condition_;
  long long max_steps_;
  Outputs& out_;
  double low_ = 0.0, high_ = 0.0;
  std::vector<PolicyBatch> batches_;
  std::vector<std::uint64_t> base_;
  std::vector<long long> episode_;
  std::vector<double> food_;
  std::vector<std::uint8_t> pending_;  // the episode ended at the last step
};

// The world of the envs: the paper's (shared by every env object), or a scenario given as the
// TOML text of unstuck.Scenario.to_toml().
std::shared_ptr<const ForagerModel> model_of(const std::string& scenario_toml) {
  static const auto paper = std::make_shared<const ForagerModel>(paper_scenario());
  if (scenario_toml.empty()) return paper;
  try {
    return std::make_shared<const ForagerModel>(scenario_from_toml(scenario_toml, "scenario"));
  } catch (const InvalidInput& e) {
    throw nb::value_error(e.what());
  }
}

// num_envs within the shared limits (unstuck/limits.hpp), checked before anything is allocated.
std::size_t checked_num_envs(std::size_t n) {
  if (n < 1 || n > static_cast<std::size_t>(limits::kMaxLanes))
    throw nb::value_error(("num_envs: expected a value in [1, " +
                           std::to_string(limits::kMaxLanes) + "], got " + std::to_string(n))
                              .c_str());
  return n;
}

class ForagerEnvs {
 public:
  ForagerEnvs(std::size_t n, const std::string& mode, const std::string& condition,
              long long max_steps, int lanes, const std::string& code,
              const std::string& scenario_toml)
      : model_(model_of(scenario_toml)), n_(checked_num_envs(n)), out_(n) {
    PolicyInput m;
    if (mode == "motors")
      m = PolicyInput::motors;
    else if (mode == "circuit")
      m = PolicyInput::circuit;
    else
      throw nb::value_error(
          ("action_mode: expected 'motors' or 'circuit', got '" + mode + "'").c_str());
    const std::optional<Condition> c = parse_condition(condition);
    if (!c)
      throw nb::value_error(("condition: unknown condition '" + condition + "' (expected " +
                             condition_choices() + ")")
                                .c_str());
    if (max_steps < 1 || max_steps > limits::kMaxSteps)
      throw nb::value_error(
          ("max_steps: expected a value in [1, 10^12], got " + std::to_string(max_steps)).c_str());
    BatchCode bc;
    if (code == "native")
      bc = BatchCode::native;
    else if (code == "portable")
      bc = BatchCode::portable;
    else
      throw nb::value_error(("code: expected 'native' or 'portable', got '" + code + "'").c_str());
    const ForagerModel& model = *model_;
    if (lanes == 0) {  // the widest the CPU runs natively; the portable code's 8 lanes otherwise
      if (bc == BatchCode::native && !PolicyBatch::supports(model, 8)) {
        lanes = PolicyBatch::supports(model, 4) ? 4 : 8;
        if (lanes == 8) bc = BatchCode::portable;
      } else {
        lanes = 8;
      }
    }
    if (lanes != 4 && lanes != 8)
      throw nb::value_error(("lanes: expected 0, 4 or 8, got " + std::to_string(lanes)).c_str());
    if (bc == BatchCode::native && !PolicyBatch::supports(model, lanes))
      throw nb::value_error(("lanes: this CPU has no native code for " + std::to_string(lanes) +
                             " lanes (code='portable' runs them)")
                                .c_str());
    impl_ = std::make_unique<Envs>(model, n, m, *c, max_steps, lanes, bc, out_);
    code_ = bc == BatchCode::native ? "native" : "portable";
  }

  std::size_t size() const { return n_; }
  int lanes() const { return impl_->lanes(); }
  const std::string& code() const { return code_; }

  void reset(std::size_t env, std::optional<std::uint64_t> seed) {
    if (env >= n_)
      throw nb::index_error(
          ("env: expected an index below " + std::to_string(n_) + ", got " + std::to_string(env))
              .c_str());
    const std::lock_guard<std::mutex> lock(mutex_);
    try {
      impl_->reset(env, seed);
    } catch (const InvalidInput& e) {
      throw nb::value_error(e.what());
    }
#if defined(UNSTUCK_PYTHON_RENDER)
    if (record_ && env == 0) {
      ForagerState& s = scratch();
      impl_->store(0, s);
      recorder_.emplace(*model_, s);
    }
#endif
  }

  // Whether env 0's path is recorded for render() (from its next reset on).
  void set_record(bool on) {
#if defined(UNSTUCK_PYTHON_RENDER)
    const std::lock_guard<std::mutex> lock(mutex_);
    record_ = on;
    if (!on) recorder_.reset();
#else
    if (on) throw nb::value_error("render_mode: this build of unstuck has no renderer (Cairo)");
#endif
  }

#if defined(UNSTUCK_PYTHON_RENDER)
  // The arena and env 0's path since its last reset, drawn by the figures' renderer
  // (render::draw_path_figure) `width` pixels wide: an (H, width, 3) uint8 RGB image.
  nb::ndarray<nb::numpy, std::uint8_t, nb::ndim<3>> render(int width) {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (!recorder_)
      throw nb::value_error("render: no path recorded (render_mode='rgb_array', then reset())");
    if (width < 64 || width > 8192)
      throw nb::value_error(
          ("width: expected 64 to 8192 pixels, got " + std::to_string(width)).c_str());
    render::PathRecorder copy = *recorder_;
    const render::PathRecord record = copy.take();
    const ForagerModel& model = *model_;
    const render::ArenaLayout layout = render::arena_layout(model.scenario(), "", width);
    const int w = width, h = static_cast<int>(std::ceil(layout.height));
    cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h);
    cairo_t* cr = cairo_create(surface);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    render::draw_path_figure(cr, layout, model, record, "", "");
    cairo_destroy(cr);
    cairo_surface_flush(surface);
    const bool ok = cairo_surface_status(surface) == CAIRO_STATUS_SUCCESS;
    auto pixels = std::make_unique<std::uint8_t[]>(static_cast<std::size_t>(w) * h * 3);
    if (ok) {
      const unsigned char* data = cairo_image_surface_get_data(surface);
      const int stride = cairo_image_surface_get_stride(surface);
      for (int y = 0; y < h; ++y) {
        const auto* row = reinterpret_cast<const std::uint32_t*>(data + y * stride);
        for (int x = 0; x < w; ++x) {
          std::uint8_t* px = &pixels[(static_cast<std::size_t>(y) * w + x) * 3];
          px[0] = static_cast<std::uint8_t>(row[x] >> 16);  // 0x00RRGGBB in native order
          px[1] = static_cast<std::uint8_t>(row[x] >> 8);
          px[2] = static_cast<std::uint8_t>(row[x]);
        }
      }
    }
    cairo_surface_destroy(surface);
    if (!ok) throw std::runtime_error("render: Cairo could not draw the image");
    std::uint8_t* data = pixels.release();
    nb::capsule owner(data, [](void* p) noexcept { delete[] static_cast<std::uint8_t*>(p); });
    return {data, {static_cast<std::size_t>(h), static_cast<std::size_t>(w), 3}, owner};
  }
#endif

  void step(nb::ndarray<const double, nb::c_contig, nb::device::cpu, nb::ndim<2>> actions) {
    if (actions.shape(0) != n_ || actions.shape(1) != 2)
      throw nb::value_error(("actions: expected shape (" + std::to_string(n_) + ", 2), got (" +
                             std::to_string(actions.shape(0)) + ", " +
                             std::to_string(actions.shape(1)) + ")")
                                .c_str());
    const double* a = actions.data();
    try {
      nb::gil_scoped_release release;
      const std::lock_guard<std::mutex> lock(mutex_);
      impl_->step(a);
#if defined(UNSTUCK_PYTHON_RENDER)
      if (recorder_) {
        ForagerState& s = scratch();
        impl_->store(0, s);
        (*recorder_)(s);
      }
#endif
    } catch (const InvalidInput& e) {
      throw nb::value_error(e.what());
    }
  }

  // The largest reading of a chemosensor: a live patch adds size / max(d², r²) <= size / r² =
  // 1 / radius_per_sqrt_size² (r = radius_per_sqrt_size · sqrt(size)); a millionth more for the
  // rounding of r².
  double chem_bound() const {
    const Scenario& sc = model_->scenario();
    const double k = sc.food.radius_per_sqrt_size;
    return static_cast<double>(sc.arena.patches.size()) / (k * k) * (1.0 + 1e-6);
  }

  double injection_amplitude() const {
    return model_->scenario().conditions.injection_amplitude;
  }

  Outputs& out() {
    return out_;
  }

  // Every env's state as bytes (Envs::save), and back: what pickle and copy.deepcopy of the
  // Python envs carry. The recorded path of a rendering is not in it: after a restore, render()
  // draws the path from the restored step on.
  nb::bytes state() {
    const std::lock_guard<std::mutex> lock(mutex_);
    std::vector<std::uint64_t> words{n_};
    for (std::size_t env = 0; env < n_; ++env) impl_->save(env, words);
    return nb::bytes(reinterpret_cast<const char*>(words.data()), words.size() * 8);
  }

  void set_state(nb::bytes data) {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (data.size() % 8 != 0 || data.size() < 8)
      throw nb::value_error("__setstate__: expected the bytes state() gives");
    std::vector<std::uint64_t> words(data.size() / 8);
    std::memcpy(words.data(), data.c_str(), data.size());
    if (words[0] != n_)
      throw nb::value_error(("__setstate__: a state of " + std::to_string(words[0]) +
                             " envs, expected " + std::to_string(n_))
                                .c_str());
    std::size_t at = 1;
    for (std::size_t env = 0; env < n_; ++env) impl_->restore(env, words, at);
    if (at != words.size()) throw nb::value_error("__setstate__: the state is longer than this env's");
#if defined(UNSTUCK_PYTHON_RENDER)
    if (record_) {
      ForagerState& s = scratch();
      impl_->store(0, s);
      recorder_.emplace(*model_, s);
    }
#endif
  }

 private:
#if defined(UNSTUCK_PYTHON_RENDER)
  ForagerState& scratch() {
    if (!scratch_) scratch_ = model_->make_state(0);
    return *scratch_;
  }
  bool record_ = false;
  std::optional<render::PathRecorder> recorder_;
  std::optional<ForagerState> scratch_;
#endif
  std::mutex mutex_;  // keeps two threads' calls on one object whole (step runs without the GIL)
  std::shared_ptr<const ForagerModel> model_;  // outlives impl_, whose envs refer to it
  std::size_t n_;
  Outputs out_;
  std::unique_ptr<Envs> impl_;
  std::string code_;
};

// A numpy view of one of the outputs (rows, then `cols` values a row if cols > 1), kept alive
// by the ForagerEnvs object `owner`.
template <class T>
nb::object view(std::vector<T>& v, std::size_t rows, std::size_t cols, nb::handle owner) {
  if (cols == 1) return nb::cast(nb::ndarray<nb::numpy, T>(v.data(), {rows}, owner));
  return nb::cast(nb::ndarray<nb::numpy, T>(v.data(), {rows, cols}, owner));
}
nb::object bool_view(std::vector<std::uint8_t>& v, std::size_t rows, nb::handle owner) {
  return nb::cast(nb::ndarray<nb::numpy, bool>(reinterpret_cast<bool*>(v.data()), {rows}, owner));
}

}  // namespace

void bind_gym(nb::module_& m) {
  nb::class_<ForagerEnvs>(
      m, "_ForagerEnvs",
      "N copies of the forager stepped together on SIMD lanes (the native part of "
      "unstuck.envs' environments).")
      .def(nb::init<std::size_t, const std::string&, const std::string&, long long, int,
                    const std::string&, const std::string&>(),
           "num_envs"_a, "action_mode"_a, "condition"_a, "max_steps"_a, "lanes"_a = 0,
           "code"_a = "native", "scenario_toml"_a = "")
      .def_prop_ro("num_envs", &ForagerEnvs::size)
      .def_prop_ro("lanes", &ForagerEnvs::lanes)
      .def_prop_ro("code", &ForagerEnvs::code)
      .def_prop_ro("injection_amplitude", &ForagerEnvs::injection_amplitude,
                   "The scenario's conditions.injection_amplitude (the circuit mode's bound).")
      .def_prop_ro("chem_bound", &ForagerEnvs::chem_bound,
                   "The largest value a chemosensor reads (the observation space's bound).")
      .def("set_record", &ForagerEnvs::set_record, "on"_a,
           "Records env 0's path for render() from its next reset on.")
#if defined(UNSTUCK_PYTHON_RENDER)
      .def("render", &ForagerEnvs::render, "width"_a = 480,
           "The arena and env 0's path drawn by the figures' renderer: (H, width, 3) uint8 RGB.")
#endif
      .def("state", &ForagerEnvs::state,
           "Every env's whole state as bytes (the trials and the episodes' bookkeeping).")
      .def("set_state", &ForagerEnvs::set_state, "state"_a,
           "Continues from a state() of envs made with the same arguments, bit for bit.")
      .def("reset", &ForagerEnvs::reset, "env"_a, "seed"_a = nb::none(),
           "Starts env's next episode (of `seed`'s if given: its first).")
      .def("step", &ForagerEnvs::step, "actions"_a.noconvert(),
           "One step of every env (float64 (num_envs, 2) actions); the GIL is released.")
      .def(
          "outputs",
          [](nb::handle self) {
            ForagerEnvs& e = nb::cast<ForagerEnvs&>(self);
            Outputs& o = e.out();
            const std::size_t n = e.size();
            nb::dict d;
            d["obs"] = view(o.obs, n, 3, self);
            d["reward"] = view(o.reward, n, 1, self);
            d["terminated"] = bool_view(o.terminated, n, self);
            d["truncated"] = bool_view(o.truncated, n, self);
            d["pose"] = view(o.pose, n, 3, self);
            d["patches_left"] = view(o.patches_left, n, 1, self);
            d["stasis"] = view(o.stasis, n, 1, self);
            d["cyclic"] = view(o.cyclic, n, 1, self);
            d["gate"] = view(o.gate, n, 1, self);
            d["steps"] = view(o.steps, n, 1, self);
            d["fault_step"] = view(o.fault_step, n, 1, self);
            return d;
          },
          "Views (no copies) of the arrays every reset and step writes, by name.");
}

}  // namespace unstuck::python
