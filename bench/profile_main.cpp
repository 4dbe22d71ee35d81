// unstuck_profile: steps one condition's trials for a fixed number of agent-steps, for
// bench/profile.sh to count instructions with callgrind (the stepping is run_steps, its stages
// functions of their own in a profiling build: UNSTUCK_PROFILE_STAGES, lanes/ops.inl).
//   unstuck_profile FAMILY LANES STEPS [CONDITION] [portable]
// FAMILY: paper or an arena family (seed 1 of it); LANES: 1 (ForagerModel::step), 4 or 8
// (ForagerBatch, native unless `portable`); STEPS: agent-steps in all. As the agent-step
// benchmarks do, trials 0 to LANES-1 of the condition (seed 1), each restarted from its start when
// it finds all food, faults or reaches 10^6 steps. Prints the agent-steps taken and the code run.
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "forager_batch.hpp"
#include "unstuck/arena_families.hpp"
#include "unstuck/detector_bank.hpp"
#include "unstuck/experiment.hpp"
#include "unstuck/forager.hpp"

namespace {

using namespace unstuck;

constexpr long long kTrialCap = 1'000'000;

[[gnu::noinline]] long long run_steps(const ForagerModel& m, Condition c, long long steps) {
  const ForagerState start = m.make_state(trial_seed(1, c, 0));
  ForagerState s = start;
  long long taken = 0;
  for (; taken < steps; ++taken) {
    m.step(c, s);
    if (s.patches_left == 0 || s.step >= kTrialCap || s.fault_step >= 0) s = start;
  }
  return taken;
}

template <int W>
[[gnu::noinline]] long long run_batch_steps(ForagerBatch<W>& batch, const ForagerModel& m,
                                            Condition c, const std::vector<ForagerState>& start,
                                            long long steps) {
  long long taken = 0;
  for (; taken < steps; taken += W) {
    batch.step();
    for (int lane = 0; lane < W; ++lane) {
      if (batch.patches_left(lane) == 0 || batch.steps(lane) >= kTrialCap ||
          batch.fault_step(lane) >= 0)
        batch.load(lane, c, start[static_cast<std::size_t>(lane)]);
    }
  }
  (void)m;
  return taken;
}

template <int W>
long long batch(const ForagerModel& m, Condition c, long long steps, BatchCode code) {
  if (code == BatchCode::native && !ForagerBatch<W>::supports(m)) {
    std::fprintf(stderr, "unstuck_profile: no native %d-lane code on this CPU\n", W);
    std::exit(2);
  }
  std::vector<ForagerState> start;
  ForagerBatch<W> b(m, code);
  for (int lane = 0; lane < W; ++lane) {
    start.push_back(m.make_state(trial_seed(1, c, lane)));
    b.load(lane, c, start.back());
  }
  return run_batch_steps<W>(b, m, c, start, steps);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: unstuck_profile FAMILY LANES STEPS [CONDITION] [portable]\n");
    return 2;
  }
  const std::string_view family = argv[1];
  const int lanes = std::atoi(argv[2]);
  const long long steps = std::atoll(argv[3]);
  const std::optional<Condition> c = parse_condition(argc > 4 ? argv[4] : "stasis+cyclic");
  const bool portable = argc > 5 && std::string_view(argv[5]) == "portable";
  const std::optional<ArenaFamily> f = parse_arena_family(family);
  if (!f || !c || (lanes != 1 && lanes != 4 && lanes != 8) || steps < 1) {
    std::fprintf(stderr, "unstuck_profile: bad FAMILY, LANES, STEPS or CONDITION\n");
    return 2;
  }
  const ForagerModel m(generate_arena(*f, 1));
  const BatchCode code = portable ? BatchCode::portable : BatchCode::native;
  const long long taken = lanes == 1   ? run_steps(m, *c, steps)
                          : lanes == 4 ? batch<4>(m, *c, steps, code)
                                       : batch<8>(m, *c, steps, code);
  std::printf("%lld agent-steps, %s, %d lanes (%s), %zu segments\n", taken,
              std::string(family).c_str(), lanes,
              lanes == 1 ? "width 1" : portable ? "portable" : "native",
              m.solids().size());
  return 0;
}
