#include "condition_text.hpp"

#include <cstdio>

namespace unstuck::render {

std::string condition_note(const ConditionDef& d, const ConditionParams& p) {
  char noise[200];
  std::snprintf(noise, sizeof noise,
                "motor noise in [-%g, %g] reaches the motors at every step (not shown by colour)",
                p.noise_amplitude, p.noise_amplitude);
  // The escape strategies from the field (docs/strategies.md) have a note of their own.
  if (const std::string_view note = strategy_note(d.strategy); !note.empty())
    return std::string(note);
  if (!d.inject) {
    return d.motor_noise ? "No random current is injected; " + std::string(noise) + "."
                         : "Chemotaxis only: no random current reaches the motors.";
  }
  std::string s;
  if (d.gate_fixed) {
    char buf[300];
    std::snprintf(buf, sizeof buf,
                  "Uniform random current in [-%g, %g] into LMI and RMI at every step, through "
                  "synapses of fixed weight %g: the whole path is driven by injection.",
                  p.injection_amplitude, p.injection_amplitude, p.random_weight);
    s = buf;
    return d.motor_noise ? s + " In addition, " + noise + "." : s;
  }
  if (d.gate_stasis && d.gate_cyclic) {
    s = "The stasis and cycle detectors together open the gate";
  } else if (d.gate_stasis && d.gate_recurrence) {
    s = "The stasis and recurrence detectors together open the gate";
  } else if (d.gate_stasis) {
    s = d.motor_noise ? "The stasis detector opens the gate"
                      : "The stasis detector alone opens the gate on the random current";
  } else {
    s = "Random current is injected into LMI and RMI, but no detector opens the gate on it";
  }
  return d.motor_noise ? s + "; in addition, " + noise + "." : s + ".";
}

}  // namespace unstuck::render
