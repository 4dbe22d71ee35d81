// The simulated forager of the paper: a differential-drive disc with two chemosensors and a
// taste sensor, controlled by the chemotaxis CTRNN, watched by the stasis and cycle detectors
// that gate random current into its motors. Core only: no files, no terminal, no graphics.
//
// Coordinates: x to the right, y downward (as the paper's figures are drawn); heading θ is
// measured from +x towards +y, so dθ/dt = k_θ (m_l − m_r) > 0 is a right turn, as in the paper.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "unstuck/conditions.hpp"
#include "unstuck/ctrnn.hpp"
#include "unstuck/detectors.hpp"
#include "unstuck/geometry.hpp"
#include "unstuck/portable_math.hpp"
#include "unstuck/random.hpp"

namespace unstuck {

/// Where the step's sines, cosines and logarithms come from.
enum class MathLibrary {
  /// unstuck's own (portable_math.hpp): the same bits on every machine and C library; one
  /// sine-cosine pair per step, the sensor directions rotated from the heading's.
  portable,
  /// The C library's std::sin, std::cos and std::log1p, three sine-cosine pairs per step (the
  /// model as first written; results can differ between C libraries in the last bit, and so
  /// can trials).
  libm,
};
std::string_view math_library_name(MathLibrary m);
std::optional<MathLibrary> parse_math_library(std::string_view name);

/// Axis-aligned rectangle [x0, x1] × [y0, y1] [length units].
struct Rect {
  double x0 = 0.0, y0 = 0.0, x1 = 0.0, y1 = 0.0;
  friend bool operator==(const Rect&, const Rect&) = default;
};

/// A food patch: a disc whose radius and chemical signal scale with its size.
struct PatchDef {
  Vec2 center;      ///< [u], inside the arena
  double size = 1;  ///< p_i, the initial amount of food and signal strength, > 0
  friend bool operator==(const PatchDef&, const PatchDef&) = default;
};

/// The arena: a walled rectangle [0, width] × [0, height] with barriers and food.
struct ArenaDef {
  double width = 100.0;           ///< [u], > 0
  double height = 100.0;          ///< [u], > 0
  std::vector<Segment> barriers;  ///< block motion, not chemicals
  std::vector<PatchDef> patches;  ///< at least one
  Rect start_region;              ///< trials start at a free point inside it
  friend bool operator==(const ArenaDef&, const ArenaDef&) = default;
};

/// How food is eaten.
struct FoodDef {
  double radius_per_sqrt_size = 3.0;  ///< patch radius = this · sqrt(size) [u], > 0
  double eat_rate = 0.05;             ///< size eaten per second of contact [size/s], > 0
  double consumed_below = 0.05;       ///< a patch smaller than this is gone [size], > 0
  friend bool operator==(const FoodDef&, const FoodDef&) = default;
};

/// The agent's body, sensors and locomotion.
struct BodyDef {
  double radius = 2.0;        ///< body radius [u], > 0
  double sensor_angle = 1.0;  ///< angle of each chemosensor from the heading [rad], (0, π/2]
  double k_v = 9.6;           ///< speed per unit mean motor rate [u/s], >= 0
  double k_theta = 1.17;      ///< turn rate per unit motor-rate difference [rad/s], >= 0
  /// Chemosensor transduction: current = chem_gain · ln(1 + c / chem_reference), a
  /// Weber-Fechner law, so steering depends on relative, not absolute, concentration.
  double chem_gain = 0.12;       ///< >= 0
  double chem_reference = 1e-4;  ///< concentration giving ln 2 [size/u²], > 0
  friend bool operator==(const BodyDef&, const BodyDef&) = default;
};

/// What distinguishes the conditions.
struct ConditionParams {
  double injection_amplitude = 1.0;  ///< random current into LMI and RMI: uniform [−a, a] per step
  double random_weight = 9.0;        ///< `random`: fixed weight of LMI→LM and RMI→RM, >= 0
  double noise_amplitude = 0.05;     ///< `stasis+noise`: uniform [−a, a] into LM and RM per step
  friend bool operator==(const ConditionParams&, const ConditionParams&) = default;
};

/// How a trial that did not find all food is classified, from its last `window_steps` steps.
struct ClassifyParams {
  long long window_steps = 20000;  ///< steps examined at the end of a failed trial, >= 1
  double stuck_extent = 4.0;       ///< stasis: the path stays within a box this wide [u]
  double loop_extent = 90.0;       ///< cycle: the path stays within a box this wide [u] ...
  double loop_turns = 10.0;        ///< ... while the heading turns at least this many times,
  long long loop_returns = 10;     ///< ... or comes back this many times, >= 1, to where ...
  double return_radius = 1.0;      ///< ... (within this distance [u], > 0) ...
  double return_heading = 0.5;     ///< ... and how (within this heading [rad], > 0) it began
  friend bool operator==(const ClassifyParams&, const ClassifyParams&) = default;
};

/// Everything that defines an experiment's world and agent. paper_scenario() is the default.
struct Scenario {
  double dt = 0.1;  ///< step duration Δt [s], > 0, <= every neuron time constant
  MathLibrary math = MathLibrary::portable;  ///< transcendental functions of the step
  ArenaDef arena;
  FoodDef food;
  BodyDef body;
  NetworkDef network;        ///< must contain LCS RCS TS LM RM LSI RSI LMI RMI
  DetectorParams detectors;  ///< their dt is overridden by Scenario::dt
  ConditionParams conditions;
  ClassifyParams classify;
  friend bool operator==(const Scenario&, const Scenario&) = default;
};

/// The built-in scenario, calibrated to the paper (docs/calibration.md).
Scenario paper_scenario();

/// The names of the neurons the forager wires its sensors and motors to.
inline constexpr std::array<const char*, 9> kRequiredNeurons = {"LCS", "RCS", "TS",  "LM", "RM",
                                                                "LSI", "RSI", "LMI", "RMI"};

/// A live food patch.
struct PatchState {
  Vec2 center;
  double size = 0.0;    ///< remaining food
  double radius = 0.0;  ///< current radius [u]
  bool eaten = false;   ///< consumed: no longer sensed, touched or drawn
  friend bool operator==(const PatchState&, const PatchState&) = default;
};

/// Scratch of ForagerModel::step, not part of the model's state: the results of the step's
/// pure computations (sensor and heading sines and cosines, the sensor logarithms, the
/// collision move, and, while the agent is not moving, the field and the network update), kept
/// with the exact bits of their inputs and reused when the same inputs come again, as they do
/// every step for an agent pinned against a barrier. A reuse gives the very bits a
/// recomputation would, so no result depends on it (tests/golden_test.cpp).
///
/// The fixed point: a reactive step (no random draws) that left every part of the state it
/// reads unchanged (pose, patches, network v and rates, inputs, gate) is a fixed point of
/// everything the step does but the detectors. Its state is kept (fixed_*); a reactive step
/// from a state with the very bits of those parts writes the kept outputs (field, taste, turn,
/// net inputs) and gives every part it reads the bits it already has, so it only does that, runs
/// the detectors and counts itself.
struct StepMemo {
  std::uint64_t model = 0;  ///< id of the ForagerModel that filled it; 0: empty
  bool pinned = false;      ///< the last step's move repeated the one before (same from, same d)
  bool sense_ok = false, turn_ok = false, move_ok = false, field_ok = false, net_ok = false;
  bool log_ok[2] = {false, false};
  double sense_heading = 0.0;                   ///< heading of left_dir, right_dir
  Vec2 left_dir, right_dir;                     ///< (cos, sin) of heading ∓ sensor angle
  double turn_heading = 0.0;                    ///< heading of move_dir
  Vec2 move_dir;                                ///< (cos, sin) of turn_heading
  double log_x[2] = {0, 0}, log_y[2] = {0, 0};  ///< log1p(x) = y, left and right
  Vec2 move_from, move_d, move_to;              ///< move_disc(from, d) = to
  Vec2 field_at[2];                             ///< concentration at field_at = field
  double field[2] = {0, 0};
  std::vector<PatchState> field_patches;  ///< the patches field was computed with (sized)
  double net_gate = 0.0;
  bool net_fixed = false;       ///< net_out's v and rates equal net_key's
  std::vector<double> net_key;  ///< v, rate, input before the step (3 n)
  std::vector<double> net_out;  ///< v, rate, net after it (3 n)
  bool fixed_ok = false;        ///< fixed_* hold a reactive fixed point
  bool fixed_finite = false;    ///< its rates were finite (so the detectors run and set the gate)
  bool fixed_fault = false;     ///< the numerical guard found it non-finite
  Vec2 fixed_position;
  double fixed_heading = 0.0, fixed_gate = 0.0, fixed_taste = 0.0, fixed_turn = 0.0;
  double fixed_chem[2] = {0, 0};  ///< chem_left, chem_right
  std::vector<PatchState> fixed_patches;
  std::vector<double> fixed_net;  ///< v, rate, net, input (4 n)
};

/// The whole mutable state of one forager trial. Copying it is a snapshot.
struct ForagerState {
  long long step = 0;  ///< steps taken
  Vec2 position;
  double heading = 0.0;  ///< [rad], in (−π, π]
  std::vector<PatchState> patches;
  int patches_left = 0;
  CtrnnState network;
  StasisDetector stasis{StasisParams{}, 3};
  CycleDetector cycle{CycleParams{}, 3};
  double gate = 0.0;        ///< weight of the gated synapses used at the next step
  double taste = 0.0;       ///< taste sensor of the last step (1 feeding, 0 not)
  double chem_left = 0.0;   ///< concentration at the left chemosensor, last step
  double chem_right = 0.0;  ///< concentration at the right chemosensor, last step
  double turn = 0.0;        ///< heading change of the last step [rad]
  Rng rng;
  long long fault_step = -1;  ///< first step whose state was not finite, or −1
  std::vector<double> input;  ///< scratch: external currents of the network
  StepMemo memo;              ///< scratch: see StepMemo
};

/// A validated scenario compiled for stepping. Immutable and shareable between threads.
class ForagerModel {
 public:
  /// Validates every part of the scenario; throws InvalidInput naming the key.
  explicit ForagerModel(const Scenario& scenario);

  const Scenario& scenario() const { return scenario_; }
  const Ctrnn& network() const { return network_; }
  /// Walls and barriers, the segments the body collides with.
  const std::vector<Segment>& solids() const { return solids_; }

  /// A start at a uniformly random free pose in the start region, drawn from a stream seeded
  /// with `seed`; the same stream then goes on as the trial's own (noise, random currents).
  ForagerState make_state(std::uint64_t seed) const;
  /// A start whose pose is drawn from a stream seeded with `start_seed` and whose own stream is
  /// seeded with `stream_seed`: trials of different conditions may share a start this way.
  ForagerState make_state(std::uint64_t start_seed, std::uint64_t stream_seed) const;
  /// A start at a given pose (must be free); the rng is seeded for the condition's noise.
  ForagerState make_state(Vec2 position, double heading, std::uint64_t seed) const;

  /// One time step: sense and eat, network, detectors and gate, motion and collision.
  /// Allocates nothing. Sets state.fault_step if the state becomes non-finite.
  void step(Condition condition, ForagerState& state) const;

  /// Concentration Σ p_i / d_i² at a point over the live patches; inside a patch, d_i is
  /// taken as the patch's radius, so the field is finite everywhere.
  double concentration(const std::vector<PatchState>& patches, Vec2 at) const;

  /// Whether a reactive step from `state` starts at the fixed point its memo holds (see
  /// StepMemo): a state such a step leaves unchanged in every part it reads. That step, and so
  /// every step after it while nothing else changes the state, only writes the fixed point's
  /// outputs, runs the detectors and the gate, and counts itself.
  bool at_reactive_fixed_point(Condition condition, const ForagerState& state) const;
  /// step(condition, state) for a state at_reactive_fixed_point(condition): the same bits,
  /// without the check (undefined for any other state). run_trial takes the steps of a trial
  /// that reached its fixed point with it.
  void step_at_fixed_point(ForagerState& state) const;
  /// `count` (>= 1) step_at_fixed_point() calls, for a fixed point whose numerical guard found
  /// nothing: the outputs written once, then the detectors and the gate run `count` times and
  /// the steps are counted. The same bits as those calls.
  void repeat_fixed_point(ForagerState& state, long long count) const;
  /// Whether the fixed point a state is at (at_reactive_fixed_point()) failed the numerical
  /// guard, so that its next step ends the trial.
  static bool fixed_point_faults(const ForagerState& state) { return state.memo.fixed_fault; }

  /// Whether a body centred at p overlaps no solid and no patch, with `margin` to spare.
  bool is_free(Vec2 p, double margin) const;
  /// Draws a free pose (position, heading) in the start region from rng; throws InvalidInput
  /// if 100,000 draws find none.
  std::pair<Vec2, double> draw_start(Rng& rng) const;

  /// Neuron indices.
  struct Wiring {
    std::size_t lcs, rcs, ts, lm, rm, lsi, rsi, lmi, rmi;
  };
  const Wiring& wiring() const { return wiring_; }

  Vec2 left_sensor(const ForagerState& s) const;
  Vec2 right_sensor(const ForagerState& s) const;

 private:
  // Step 3: the detectors on LSI, RSI and TS (reward = taste), and the gate for the next step.
  void observe_and_gate(const ConditionDef& condition, ForagerState& state) const;
  template <int Width>
  friend class ForagerBatch;

  Scenario scenario_;
  Ctrnn network_;
  std::vector<Segment> solids_;
  PreparedSolids prepared_solids_;  // solids_ with their collision data computed once
  Wiring wiring_{};
  SinCos sensor_angle_;   // sin and cos of body.sensor_angle (portable maths)
  std::uint64_t id_ = 0;  // distinct per constructed model: whose results a StepMemo holds
};

}  // namespace unstuck
