// The simulated forager of the paper: a differential-drive disc with two chemosensors and a
// taste sensor, controlled by the chemotaxis CTRNN, watched by the stasis and cycle detectors
// that gate random current into its motors. Core only: no files, no terminal, no graphics.
//
// Coordinates: x to the right, y downward (as the paper's figures are drawn); heading θ is
// measured from +x towards +y, so dθ/dt = k_θ (m_l − m_r) > 0 is a right turn, as in the paper.
#pragma once

#include <array>
#include <cstdint>
#include <iterator>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "unstuck/conditions.hpp"
#include "unstuck/ctrnn.hpp"
#include "unstuck/scale.hpp"
#include "unstuck/detectors.hpp"
#include "unstuck/geometry.hpp"
#include "unstuck/portable_math.hpp"
#include "unstuck/random.hpp"

namespace unstuck {


/// Axis-aligned rectangle [x0, x1] × [y0, y1] [length units].
struct Rect {
  double x0 = 0.0, y0 = 0.0, x1 = 0.0, y1 = 0.0;
  friend bool operator==(const Rect&, const Rect&) = default;
};

/// A food patch: a disc whose radius and chemical signal scale with its size.
struct PatchDef {
  Vec2 center;      ///< [u], inside the arena
  double size = 1;  ///< p_i, the initial amount of food and signal strength, > 0
  /// A decoy: emits the signal of its size but holds no food: it is never eaten, never tasted,
  /// never regrows, and finding all food does not need it. At least one patch is not a decoy.
  bool decoy = false;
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
  /// Regrowth [size/s], >= 0 (0: food never grows back). In each step that no one eats from
  /// it, a patch grows by regrow_rate · dt, up to its initial size; a consumed patch grows
  /// back from nothing and is there again (sensed, tasted, eaten) once its size reaches
  /// consumed_below. Finding all food means eating every patch that is not a decoy down
  /// (below consumed_below) at least once.
  double regrow_rate = 0.0;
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

/// The constants of the escape strategies from the field (docs/strategies.md, which gives their
/// sources and how the defaults are scaled from them to the body: lengths by the body's radius
/// against the robot's, 2 u to 0.2 m, times in seconds as they are). Scenario keys
/// strategies.NAME.KEY, NAME the strategy's name (strategy_name()).
struct StrategyParams {
  /// Nav2's SimpleProgressChecker (0.5 m in 10 s) and the recovery of its default behaviour
  /// tree: a RoundRobin of ClearingActions, Spin 1.57 rad at 1 rad/s, Wait 5 s and BackUp
  /// 0.30 m at 0.05 m/s, moving on to the next behaviour after each, not reset by progress,
  /// under a RecoveryNode of 6 retries; move_base's resetting ladder is reset_on_progress.
  struct ProgressRecovery {
    double radius = metres(0.5);         ///< required movement radius [u], > 0
    double time = 10.0;                  ///< movement time allowance [s], >= dt
    double spin_angle = 1.57;            ///< rung 2: turn in place by this [rad], > 0
    double spin_rate = 1.0;              ///< ... at this rate [rad/s], > 0
    double wait_time = 5.0;              ///< rung 3: stand still this long [s], >= dt
    double backup_length = metres(0.30); ///< rung 4: back up this far [u], > 0
    double backup_speed = metres(0.05);  ///< ... at this speed [u/s], > 0
    /// Recoveries that succeed without a reward before the checker gives up until the next
    /// reward (Nav2's RecoveryNode number_of_retries: the navigation aborts), >= 0.
    long long retries = 6;
    /// false: the round robin goes on from the rung after the last one run (Nav2); true:
    /// progress resets it to its first rung (move_base's recovery_index_ = 0).
    bool reset_on_progress = false;
    friend bool operator==(const ProgressRecovery&, const ProgressRecovery&) = default;
  } progress_recovery;
  /// The same progress check, and a random recovery: turn in place at turn_rate to a heading
  /// uniform in [−π, π) (a turn by a uniform angle, the shorter way), then drive straight at
  /// `speed` for drive_time, overriding the motors; then a new baseline.
  struct ProgressRandomTurn {
    double radius = metres(0.5);  ///< required movement radius [u], > 0 (as progress-recovery)
    double time = 10.0;           ///< movement time allowance [s], >= dt (as progress-recovery)
    double turn_rate = 1.0;       ///< [rad/s], > 0: Nav2's Spin max_rotational_vel
    double drive_time = 5.0;      ///< [s], >= dt: Nav2's Wait, the tree's time per behaviour
    double speed = 4.8;           ///< [u/s], > 0: k_v × the motors' tonic rate 0.5, the cruise
    friend bool operator==(const ProgressRandomTurn&, const ProgressRandomTurn&) = default;
  } progress_random_turn;
  /// No reward for `time` opens the gate at `weight` for `duration` or until a reward.
  struct RewardTimeout {
    double time = 20.0;      ///< [s] without reward, >= dt
    double duration = 10.0;  ///< [s] the gate stays open, >= dt
    double weight = 8.0;     ///< the gate's weight while open (detectors.gate.w_max's default), >= 0
    friend bool operator==(const RewardTimeout&, const RewardTimeout&) = default;
  } reward_timeout;
  /// Lévy walk: reorientations at intervals l / speed, l from P(l) ∝ l^−mu on [min_length, the
  /// arena's larger side], while no reward has come for `time`.
  struct Levy {
    double time = 10.0;       ///< [s] without reward before the walk starts, >= dt
    double mu = 2.0;          ///< the power law's exponent, in (1, 3]
    double min_length = metres(0.2);  ///< the shortest flight [u], > 0, below the arena's larger
                                      ///< side: one robot (and body) radius
    double speed = 4.8;       ///< cruising speed, lengths into times [u/s], > 0: k_v × the
                              ///< motors' tonic rate 0.5
    friend bool operator==(const Levy&, const Levy&) = default;
  } levy;
  /// Avoid-past: visit counts (seconds spent) on a grid of `cell`-sized squares over the arena;
  /// current gain · (the count gradient's component across the heading), clamped to ±max_current,
  /// into LM and out of RM, turning the body down the gradient.
  struct AvoidPast {
    double cell = metres(0.5); ///< grid cell side [u], > 0, at most 4096 cells over the arena
    double gain = 0.1;         ///< current per unit gradient [per s/u], >= 0
    double max_current = 0.25; ///< the steering current's bound, >= 0
    friend bool operator==(const AvoidPast&, const AvoidPast&) = default;
  } avoid_past;
  friend bool operator==(const StrategyParams&, const StrategyParams&) = default;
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
  ArenaDef arena;
  FoodDef food;
  BodyDef body;
  NetworkDef network;        ///< must contain LCS RCS TS LM RM LSI RSI LMI RMI
  DetectorParams detectors;  ///< its dt is overridden by Scenario::dt
  ConditionParams conditions;
  StrategyParams strategies;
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
  bool eaten = false;   ///< consumed: no longer sensed, touched or drawn (until it regrows)
  bool found = false;   ///< consumed at least once: it counts as found
  friend bool operator==(const PatchState&, const PatchState&) = default;
};

/// The member types of one agent's state (ForagerState = BasicForagerState<AgentFieldTypes>):
/// plain doubles and integers, the patches, the network and the stream. Masks are integers with
/// all bits set (−1) for true and 0 for false.
struct AgentFieldTypes {
  static constexpr int kWidth = 1;
  using Real = double;
  using Int = std::int64_t;
  using Bits = std::uint64_t;
  using Vec = Vec2;
  using Patches = std::vector<PatchState>;
  using Network = CtrnnState;
  using Stream = Rng;
  using RealArray = std::vector<double>;  ///< a run-time number of Real
  using IntArray = std::vector<std::int64_t>;
  using Counts = std::vector<double>;
  using Sensors = double[3];  ///< the detectors' watched sensors: LSI, RSI, TS
};

/// What a field of the forager's state is to the step. The kind, declared with the field,
/// decides which fields the fixed-point key holds (state, alone: fixed_point.hpp).
enum class FieldKind : std::uint8_t {
  state,     ///< read by the next step: the pose, the patches, the network's v and rate, the gate
  output,    ///< written by the step for its observers and never read by it: the field at the
             ///< chemosensors, the taste, the turn, the network's net inputs
  tally,     ///< counted by the step and read only to be counted on: the step, the patches
             ///< left, the fault step
  detector,  ///< the detectors' state (in a deterministic condition they feed a shut gate only)
  strategy,  ///< the escape strategies' state, read only in the lanes of a strategy's row
  stream,    ///< the random stream, which a condition without random draws never advances
};

/// A field as BasicForagerState::for_each_field gives it: its name ("position.x",
/// "stasis.sigma") and kind. Converts to its name.
struct Field {
  const char* name;
  FieldKind kind;
  constexpr operator const char*() const { return name; }
};

// The forager's fields, declared once, MuJoCo-style (its mjxmacro.h), as
// X(type, name, initialiser, ...): type a member type of the lane types T (Real, Int, Vec,
// Patches, Network, Stream, Sensors, RealArray, IntArray, Counts), the initialiser `{}` or
// `= value`, then the list's own arguments. The structs are made from these lists, and so are
// for_each_field (and through it a batch's load and store, the fixed-point key and the tests'
// comparisons) and make_lane_state (lanes/types.hpp). The detectors' lists are detectors.hpp's.

/// The escape strategies (docs/strategies.md). progress-recovery: the baseline pose and its step
/// (−1: take the next pose as the baseline; −2: retries exhausted, waiting for a reward), the
/// next rung of the round robin (0 clear, 1 spin, 2 wait, 3 back up), the action under way (0
/// none, else rung + 1) and its steps left, the recoveries that succeeded since the last reward,
/// the pose at the back-up's last step (a blocked back-up fails), and the counts of the rungs
/// started, of the rungs that failed and of the times the retries ran out. progress-random-turn:
/// the same baseline, action (1 turning, 2 driving) and steps left, and the turn of each step of
/// its turn (the recoveries it started in fired_spin). reward-timeout and
/// levy: the step from which time without reward counts (a reward's next step; reward-timeout
/// also restarts it when its window closes); reward-timeout's steps of open gate left; levy's
/// step of the next reorientation (−1: not walking). avoid-past: seconds spent in each grid cell, row by
/// row (ForagerModel::visit_grid()).
#define UNSTUCK_STRATEGY_FIELDS(X, ...)                               \
  X(Real, base_x, {}, __VA_ARGS__)                                    \
  X(Real, base_y, {}, __VA_ARGS__)                                    \
  X(Int, base_step, = typename T::Int{} - 1, __VA_ARGS__)             \
  X(Int, rung, {}, __VA_ARGS__)                                       \
  X(Int, action, {}, __VA_ARGS__)                                     \
  X(Int, action_left, {}, __VA_ARGS__)                                \
  X(Int, retries, {}, __VA_ARGS__)                                    \
  X(Real, last_x, {}, __VA_ARGS__)                                    \
  X(Real, last_y, {}, __VA_ARGS__)                                    \
  X(Int, fired_clear, {}, __VA_ARGS__)                                \
  X(Int, fired_spin, {}, __VA_ARGS__)                                 \
  X(Int, fired_wait, {}, __VA_ARGS__)                                 \
  X(Int, fired_backup, {}, __VA_ARGS__)                               \
  X(Int, rung_failures, {}, __VA_ARGS__)                              \
  X(Int, gave_up, {}, __VA_ARGS__)                                    \
  X(Real, turn_step, {}, __VA_ARGS__)                                 \
  X(Int, quiet_since, {}, __VA_ARGS__)                                \
  X(Int, open_left, {}, __VA_ARGS__)                                  \
  X(Int, next_turn, = typename T::Int{} - 1, __VA_ARGS__)             \
  X(Counts, visits, {}, __VA_ARGS__)

/// The forager's own fields, X(type, name, initialiser, kind): the steps taken; the position;
/// the heading [rad], in (−π, π]; (cos, sin) of the heading, portable_sin_cos's bits (the step
/// computes one sine-cosine pair, for the new heading); the food patches; the patches left (not
/// decoys, not yet found); the
/// network (v, rate and net: the last step's total input, for inspection); the weight of the
/// gated synapses used at the next step; the taste sensor of the last step (1 feeding, 0 not);
/// the concentration at the left and the right chemosensor, last step; the heading change of
/// the last step [rad]; the random stream; the first step whose state was not finite, or −1.
#define UNSTUCK_FORAGER_FIELDS(X)                       \
  X(Int, step, {}, tally)                               \
  X(Vec, position, {}, state)                           \
  X(Real, heading, {}, state)                           \
  X(Vec, heading_dir, {}, state)                        \
  X(Patches, patches, {}, state)                        \
  X(Int, patches_left, {}, tally)                       \
  X(Network, network, {}, state)                        \
  X(Real, gate, {}, state)                              \
  X(Real, taste, {}, output)                            \
  X(Real, chem_left, {}, output)                        \
  X(Real, chem_right, {}, output)                       \
  X(Real, turn, {}, output)                             \
  X(Stream, rng, {}, stream)                            \
  X(Int, fault_step, = typename T::Int{} - 1, tally)

/// The forager's parts, X(state template, name, field list, kind): the detectors on the
/// watched sensors and the escape strategies.
#define UNSTUCK_FORAGER_PARTS(X)                                     \
  X(BasicStasisState, stasis, UNSTUCK_STASIS_FIELDS, detector)       \
  X(BasicCycleState, cycle, UNSTUCK_CYCLE_FIELDS, detector)          \
  X(BasicRecurrenceState, recurrence, UNSTUCK_RECURRENCE_FIELDS, detector) \
  X(BasicStrategyState, strategy, UNSTUCK_STRATEGY_FIELDS, strategy)

#define UNSTUCK_DECLARE_STATE_FIELD(type, name, init, ...) typename T::type name init;
#define UNSTUCK_DECLARE_STATE_PART(part, name, list, kind) part<T> name;

/// The escape strategies' state (UNSTUCK_STRATEGY_FIELDS); a lane's fields are those of its
/// condition's strategy, the others stay as make_state left them.
template <class T>
struct BasicStrategyState {
  UNSTUCK_STRATEGY_FIELDS(UNSTUCK_DECLARE_STATE_FIELD)
};

/// The whole mutable state of forager trials, one per lane of T (AgentFieldTypes: one trial; a
/// copy is a snapshot): UNSTUCK_FORAGER_FIELDS and UNSTUCK_FORAGER_PARTS. Defined once for every
/// width; for_each_field() lists its fields, and loading and storing SIMD lanes, the tests'
/// comparisons and the fixed-point key all go through it. Parameters live in ForagerModel;
/// scratch lives in the step.
template <class T>
struct BasicForagerState {
  using Real = typename T::Real;
  using Int = typename T::Int;
  UNSTUCK_FORAGER_FIELDS(UNSTUCK_DECLARE_STATE_FIELD)
  UNSTUCK_FORAGER_PARTS(UNSTUCK_DECLARE_STATE_PART)

  /// Calls f(field, field of s...) for every field of the states `s` (of this type or of
  /// another width's BasicForagerState, with the same network and patch count), `field` its
  /// Field (name and kind), in the lists' order, arrays element by element: a Vec as x and y,
  /// the patches' size, radius and eaten and the network's v, rate and net through
  /// patch_size(), network_v() ... of each state's type, the stream as its four words.
  template <class F, class First, class... S>
  static void for_each_field(F&& f, First& first, S&... s);
};

#undef UNSTUCK_DECLARE_STATE_FIELD
#undef UNSTUCK_DECLARE_STATE_PART

/// What one agent's state is: BasicForagerState of one lane.
using ForagerState = BasicForagerState<AgentFieldTypes>;

// The accessors for_each_field() and the step use, for one agent's state.
inline std::size_t patch_count(const ForagerState& s) { return s.patches.size(); }
inline std::size_t neuron_count(const ForagerState& s) { return s.network.v.size(); }
inline double& patch_size(ForagerState& s, std::size_t p) { return s.patches[p].size; }
inline double& patch_radius(ForagerState& s, std::size_t p) { return s.patches[p].radius; }
inline bool& patch_eaten(ForagerState& s, std::size_t p) { return s.patches[p].eaten; }
inline bool& patch_found(ForagerState& s, std::size_t p) { return s.patches[p].found; }
inline double& network_v(ForagerState& s, std::size_t i) { return s.network.v[i]; }
inline double& network_rate(ForagerState& s, std::size_t i) { return s.network.rate[i]; }
inline double& network_net(ForagerState& s, std::size_t i) { return s.network.net[i]; }
inline std::uint64_t (&stream_words(ForagerState& s))[4] { return s.rng.words(); }

// How for_each_field visits a field of each type (f, first and s are its arguments).
#define UNSTUCK_VISIT_Real(path, label, kind) f(Field{label, FieldKind::kind}, first.path, s.path...);
#define UNSTUCK_VISIT_Int(path, label, kind) UNSTUCK_VISIT_Real(path, label, kind)
#define UNSTUCK_VISIT_Vec(path, label, kind)                               \
  f(Field{label ".x", FieldKind::kind}, first.path.x, s.path.x...);        \
  f(Field{label ".y", FieldKind::kind}, first.path.y, s.path.y...);
#define UNSTUCK_VISIT_Sensors(path, label, kind)                            \
  for (std::size_t i = 0; i < std::size(first.path); ++i)                  \
    f(Field{label, FieldKind::kind}, first.path[i], s.path[i]...);
#define UNSTUCK_VISIT_RealArray(path, label, kind)                          \
  for (std::size_t j = 0; j < first.path.size(); ++j)                      \
    f(Field{label, FieldKind::kind}, first.path[j], s.path[j]...);
#define UNSTUCK_VISIT_IntArray(path, label, kind) UNSTUCK_VISIT_RealArray(path, label, kind)
#define UNSTUCK_VISIT_Counts(path, label, kind) UNSTUCK_VISIT_RealArray(path, label, kind)
#define UNSTUCK_VISIT_Patches(path, label, kind)                                           \
  for (std::size_t p = 0; p < patch_count(first); ++p) {                                   \
    f(Field{label ".size", FieldKind::kind}, patch_size(first, p), patch_size(s, p)...);       \
    f(Field{label ".radius", FieldKind::kind}, patch_radius(first, p), patch_radius(s, p)...); \
    f(Field{label ".eaten", FieldKind::kind}, patch_eaten(first, p), patch_eaten(s, p)...);    \
    f(Field{label ".found", FieldKind::kind}, patch_found(first, p), patch_found(s, p)...);    \
  }
#define UNSTUCK_VISIT_Network(path, label, kind)                                           \
  for (std::size_t i = 0; i < neuron_count(first); ++i) {                                  \
    f(Field{label ".v", FieldKind::kind}, network_v(first, i), network_v(s, i)...);         \
    f(Field{label ".rate", FieldKind::kind}, network_rate(first, i), network_rate(s, i)...); \
    f(Field{label ".net", FieldKind::output}, network_net(first, i), network_net(s, i)...); \
  }
#define UNSTUCK_VISIT_Stream(path, label, kind) \
  for (int j = 0; j < 4; ++j)                   \
    f(Field{label, FieldKind::kind}, stream_words(first)[j], stream_words(s)[j]...);
#define UNSTUCK_VISIT_FIELD(type, name, init, kind) UNSTUCK_VISIT_##type(name, #name, kind)
#define UNSTUCK_VISIT_PART_FIELD(type, name, init, part, kind) \
  UNSTUCK_VISIT_##type(part.name, #part "." #name, kind)
#define UNSTUCK_VISIT_PART(part_template, part, list, kind) list(UNSTUCK_VISIT_PART_FIELD, part, kind)

template <class T>
template <class F, class First, class... S>
void BasicForagerState<T>::for_each_field(F&& f, First& first, S&... s) {
  UNSTUCK_FORAGER_FIELDS(UNSTUCK_VISIT_FIELD)
  UNSTUCK_FORAGER_PARTS(UNSTUCK_VISIT_PART)
}

#undef UNSTUCK_VISIT_PART
#undef UNSTUCK_VISIT_PART_FIELD
#undef UNSTUCK_VISIT_FIELD

namespace detail {
struct ModelInternals;
}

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

  /// One time step: sense and eat, network, detectors and gate, motion and collision (the
  /// width-1 instance of the step the SIMD batches run). Allocates nothing. Sets
  /// state.fault_step if the state becomes non-finite.
  void step(Condition condition, ForagerState& state) const;
  /// The same step for a behaviour that need not be a row of the condition table (the step
  /// reads only the row's flags and strategy): `unstuck evaluate`'s observer agents, such as
  /// the chemotaxis circuit with motor noise alone. A table row's def() gives step(row)'s bits.
  void step(const ConditionDef& behaviour, ForagerState& state) const;

  /// Concentration Σ p_i / d_i² at a point over the live patches; inside a patch, d_i is
  /// taken as the patch's radius, so the field is finite everywhere.
  double concentration(const std::vector<PatchState>& patches, Vec2 at) const;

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

  /// avoid-past's grid: `columns` × `rows` cells of side strategies.avoid-past.cell from the
  /// arena's corner (0, 0), covering the arena.
  struct VisitGrid {
    std::int64_t columns = 0, rows = 0;
    std::size_t cells() const { return static_cast<std::size_t>(columns * rows); }
  };
  const VisitGrid& visit_grid() const { return visit_grid_; }

  /// sin and cos of body.sensor_angle (portable maths).
  SinCos sensor_angle() const { return sensor_angle_; }

  /// Throws InvalidInput if the recurrence detector cannot run at this scenario's dt (its lag
  /// at or past the ring's memory, slots*stride*dt). The constructor checks the recurrence
  /// constants alone; what runs the detector (a condition that gates on it, an observer of it)
  /// calls this, so a scenario is not refused for a detector none of its runs use.
  void require_recurrence() const;

 private:
  friend struct detail::ModelInternals;  // the step's access (src/core/lanes/types.hpp)
  Scenario scenario_;
  Ctrnn network_;
  std::vector<Segment> solids_;
  PreparedSolids prepared_solids_;  // solids_ with their collision data computed once
  Wiring wiring_{};
  VisitGrid visit_grid_;
  SinCos sensor_angle_;
  std::string recurrence_error_;  // why the recurrence detector cannot run, or empty
};

}  // namespace unstuck
