// A trial's final state from the WebAssembly build of the core (scripts/wasm-check.sh): runs
// trial TRIAL of CONDITION (experiment seed SEED, independent starts, the built-in scenario) for
// at most MAX_STEPS as `unstuck run` does, and prints the state after its last step as the row
// `unstuck run --trace` writes for it (step, x, y, heading, stasis, cyclic, gate, patches_left),
// doubles in "%.17g", so that the two can be compared bit for bit.
#include <cstdio>
#include <cstdlib>

#include "unstuck/experiment.hpp"
#include "unstuck/trial.hpp"

int main(int argc, char** argv) {
  using namespace unstuck;
  if (argc != 5) {
    std::fprintf(stderr, "usage: final_state CONDITION SEED TRIAL MAX_STEPS\n");
    return 2;
  }
  const auto condition = parse_condition(argv[1]);
  if (!condition) {
    std::fprintf(stderr, "final_state: unknown condition '%s'\n", argv[1]);
    return 2;
  }
  const Scenario scenario = paper_scenario();
  const ForagerModel model(scenario);
  ForagerState s = make_trial_state(model, std::strtoull(argv[2], nullptr, 10), *condition,
                                    std::atoi(argv[3]), Starts::independent);
  FailureClassifier classifier(scenario.classify);
  advance_trial(model, *condition, s, std::atoll(argv[4]), classifier);
  std::printf("%lld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d\n", static_cast<long long>(s.step),
              s.position.x, s.position.y, s.heading, s.stasis.level(), s.cycle.level(), s.gate,
              static_cast<int>(s.patches_left));
  return 0;
}
