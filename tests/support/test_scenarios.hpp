// Small, self-contained scenarios for the tests. They never use the calibrated paper scenario's
// constants, so the tests do not move when the model is recalibrated.
#pragma once

#include <filesystem>
#include <string>
#include <unistd.h>

#include "unstuck/forager.hpp"

#include "scratch_dir.hpp"

namespace unstuck::testing {

/// The nine neurons the forager wires to, all with time constant tau, plus motor bias.
/// `chemotaxis`: crossed LCS/RCS -> LM/RM steering (turns toward the stronger side) and
/// taste inhibition of the motors; otherwise the motors are driven by their bias alone.
inline NetworkDef test_network(double motor_bias, bool chemotaxis, double tau = 0.1) {
  NetworkDef net;
  for (const char* name : kRequiredNeurons) net.neurons.push_back({name, tau, 0.0, 0.0});
  net.neurons.push_back({"LI", tau, 0.0, 0.0});
  net.neurons.push_back({"RI", tau, 0.0, 0.0});
  for (NeuronDef& n : net.neurons) {
    if (n.name == "LM" || n.name == "RM") n.bias = motor_bias;
  }
  if (chemotaxis) {
    net.synapses = {
        {"RCS", "LI", 20.0, false}, {"LCS", "LI", -20.0, false},
        {"LCS", "RI", 20.0, false}, {"RCS", "RI", -20.0, false},
        {"LI", "LM", 0.5, false},   {"RI", "RM", 0.5, false},
        {"TS", "LM", -2.0, false},  {"TS", "RM", -2.0, false},
    };
  }
  net.synapses.push_back({"LCS", "LSI", 1.0, false});
  net.synapses.push_back({"RCS", "RSI", 1.0, false});
  net.synapses.push_back({"LMI", "LM", 1.0, true});
  net.synapses.push_back({"RMI", "RM", 1.0, true});
  return net;
}

/// A 100 x 100 open arena with one patch (size 1, radius 3) at (50, 80), body radius 2,
/// start region in the upper half, dt 0.1 s.
inline Scenario open_scenario(double motor_bias = 0.5, bool chemotaxis = true) {
  Scenario s;
  s.dt = 0.1;
  s.arena.width = 100.0;
  s.arena.height = 100.0;
  s.arena.patches = {{{50.0, 80.0}, 1.0}};
  s.arena.start_region = {10.0, 10.0, 90.0, 45.0};
  s.food = {3.0, 0.05, 0.05};
  s.body = {2.0, 1.0, 10.0, 2.0, 0.12, 1e-4};
  s.network = test_network(motor_bias, chemotaxis);
  s.classify = {500, 4.0, 50.0, 10.0};
  return s;
}

/// As open_scenario, with a horizontal barrier across the whole arena at y = 50, between the
/// start region (above) and the patch (below): the food cannot be reached.
inline Scenario walled_scenario(double motor_bias = 0.5, bool chemotaxis = true) {
  Scenario s = open_scenario(motor_bias, chemotaxis);
  s.arena.barriers = {{{0.0, 50.0}, {100.0, 50.0}}};
  return s;
}

}  // namespace unstuck::testing
