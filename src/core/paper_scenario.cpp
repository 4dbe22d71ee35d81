// The built-in scenario: the paper's arena and agent as far as its text pins them, with the
// constants it leaves open chosen and calibrated as docs/calibration.md explains.
#include "unstuck/forager.hpp"

namespace unstuck {

namespace {

NetworkDef chemotaxis_circuit() {
  NetworkDef net;
  // name, time constant [s], firing threshold, bias (tonic current)
  net.neurons = {
      {"LCS", 0.1, 0.0, 0.0},  // left chemosensor neuron
      {"RCS", 0.1, 0.0, 0.0},  // right chemosensor neuron
      {"TS", 1.0, 0.0, 0.0},   // taste sensor neuron (slow: see docs/model.md)
      {"LI", 0.2, 0.0, 0.0},   // left interneuron: right side stronger -> turn right
      {"RI", 0.2, 0.0, 0.0},   // right interneuron
      {"LM", 0.3, 0.0, 0.5},   // left motor neuron, tonic forward drive
      {"RM", 0.3, 0.0, 0.5},   // right motor neuron
      {"LSI", 10.0, 0.0, 0.0},  // left sensory integrator (watched by the detectors)
      {"RSI", 10.0, 0.0, 0.0},  // right sensory integrator
      {"LMI", 0.3, 0.0, 0.0},  // left motor integrator (random current)
      {"RMI", 0.3, 0.0, 0.0},  // right motor integrator
  };
  // from, to, weight, gated
  net.synapses = {
      {"RCS", "LI", 20.0, false}, {"LCS", "LI", -20.0, false},
      {"LCS", "RI", 20.0, false}, {"RCS", "RI", -20.0, false},
      {"LI", "LM", 0.5, false},   {"RI", "RM", 0.5, false},
      {"TS", "LM", -2.0, false},  {"TS", "RM", -2.0, false},
      {"LCS", "LSI", 1.0, false}, {"RCS", "RSI", 1.0, false},
      // Gated push-pull: random activity steers without changing the mean speed.
      {"LMI", "LM", 1.0, true},   {"RMI", "RM", 1.0, true},
      {"LMI", "RM", -1.0, true},  {"RMI", "LM", -1.0, true},
  };
  return net;
}

}  // namespace

Scenario paper_scenario() {
  Scenario s;
  s.dt = 0.1;
  ArenaDef& a = s.arena;
  a.width = 100.0;
  a.height = 100.0;
  // The way down: east through the 8 u gap between B2's foot and B1 into the chamber under
  // the roof, then down past B1's east end. Chemotaxis pulls south-west, so it never heads
  // east through the gap (docs/model.md, "Arena").
  a.barriers = {
      {{0.0, 60.0}, {90.0, 60.0}},   // B1: separates the lower food from the upper part
      {{80.0, 52.0}, {80.0, 30.0}},  // B2: the chamber's west wall, open below y = 52
      {{80.0, 30.0}, {100.0, 30.0}}, // roof: long arcs from the upper patches slide off it west
  };
  a.patches = {
      {{30.0, 22.0}, 1.0},  // upper left, eaten first from the start region
      {{14.0, 40.0}, 1.0},  // upper left, left heading south-west towards the barrier
      {{20.0, 84.0}, 1.0},  // lower
      {{40.0, 86.0}, 1.0},  // lower
  };
  a.start_region = {40.0, 5.0, 77.0, 30.0};
  s.network = chemotaxis_circuit();
  return s;
}

}  // namespace unstuck
