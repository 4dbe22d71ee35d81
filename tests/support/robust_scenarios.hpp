// Small scenarios of the robustness tests, fully specified here (arena, body, network), so that
// the tests do not move when the paper scenario is recalibrated.
#pragma once

#include "unstuck/forager.hpp"

namespace unstuck::testing {

/// The nine neurons the forager needs, with chemotaxis (crossed sensors to motors), taste
/// inhibition, slow sensory integrators and gated injection synapses.
inline NetworkDef robust_network(double tau = 0.5, double motor_bias = 0.6) {
  NetworkDef net;
  for (const char* name : kRequiredNeurons) net.neurons.push_back({name, tau, 0.0, 0.0});
  for (NeuronDef& n : net.neurons) {
    if (n.name == "LM" || n.name == "RM") n.bias = motor_bias;
    if (n.name == "LSI" || n.name == "RSI") n.time_constant = 20 * tau;
  }
  net.synapses = {
      {"RCS", "LM", 0.4, false},  {"LCS", "RM", 0.4, false},  {"TS", "LM", -3.0, false},
      {"TS", "RM", -3.0, false},  {"LCS", "LSI", 1.0, false}, {"RCS", "RSI", 1.0, false},
      {"LMI", "LM", 1.0, true},   {"RMI", "RM", 1.0, true},
  };
  return net;
}

/// A 100 x 100 arena with one patch (size 1) at (50, 80), start region in the upper part.
/// With `walled`, a barrier across the whole arena at y = 50 makes the food unreachable, so
/// every trial runs to its step limit.
inline Scenario robust_scenario(bool walled = false) {
  Scenario s;
  s.dt = 0.1;
  s.arena.width = 100.0;
  s.arena.height = 100.0;
  s.arena.patches = {{{50.0, 80.0}, 1.0}};
  if (walled) s.arena.barriers = {{{0.0, 50.0}, {100.0, 50.0}}};
  s.arena.start_region = {10.0, 10.0, 90.0, 40.0};
  s.food = {3.0, 0.05, 0.05};
  s.body = {2.0, 1.0, 10.0, 2.0, 0.12, 1e-4};
  s.network = robust_network();
  s.classify = {500, 4.0, 50.0, 10.0};
  return s;
}

}  // namespace unstuck::testing
