// The reactive fixed-point shortcut (advance_trial, trial.cpp): a wrapper around the step, not a
// part of it.
#pragma once

#include <cstdint>
#include <vector>

#include "unstuck/forager.hpp"

namespace unstuck {

/// The bits of every field a step reads (ForagerState::for_each_field's fields but the step
/// count, the detectors, which feed a shut gate only, the stream, which a condition without
/// random draws never advances, and the step's outputs: the field at the sensors, taste, turn,
/// net inputs, patches left, fault step).
class FixedPointKey {
 public:
  /// Takes the key of `state`.
  void take(ForagerState& state);
  /// Whether `state` has the bits of the key taken last.
  bool matches(ForagerState& state) const;

 private:
  std::vector<std::uint64_t> bits_;
  // Per field of for_each_field's list: whether the step reads it (decided by name once per
  // state shape, so that a take or a match is a pass over the fields with no string compare).
  std::vector<char> read_;
};

/// `count` (>= 1) steps of a reactive trial at a fixed point (a state whose step left every
/// field it reads with the same bits, so that every later step writes the same outputs): the
/// detectors observe the same sample `count` times and the steps are counted. The same bits as
/// stepping. (The recurrence detector runs only for conditions whose gate it feeds, none of them
/// deterministic: its state stays as it is, as the step leaves it.)
void repeat_fixed_point(const ForagerModel& model, ForagerState& state, long long count);

}  // namespace unstuck
