// What a policy sets in one step of a lane: the action input of the Gymnasium environments
// (src/python/gym_binding.cpp). A step given no ActionLanes (the experiments, the CLI) is the
// paper's step, bit for bit; lanes outside an action's masks step as without one.
#pragma once

#include "lanes/types.hpp"

namespace unstuck {

/// A policy's inputs to one step of W lanes.
template <int W>
struct ActionLanes {
  /// All ones where the policy drives the motors: motor_left and motor_right take the place of
  /// LM's and RM's firing rates in the differential drive (the network still runs).
  typename Lanes<W>::Int motors{};
  typename Lanes<W>::Real motor_left{}, motor_right{};
  /// All ones where the policy sets the currents into LMI and RMI: current_left and
  /// current_right take the place of the condition's random currents (I_LMI, I_RMI; they reach
  /// the motors through the gated LMI→LM and RMI→RM synapses).
  typename Lanes<W>::Int currents{};
  typename Lanes<W>::Real current_left{}, current_right{};
};

}  // namespace unstuck
