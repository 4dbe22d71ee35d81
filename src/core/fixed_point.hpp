// The reactive fixed-point shortcut (advance_trial, trial.cpp): a wrapper around the step, not a
// part of it.
#pragma once

#include <cstdint>
#include <vector>

#include "unstuck/forager.hpp"

namespace unstuck {

/// The bits of every field a step reads: ForagerState::for_each_field's fields of kind
/// FieldKind::state. The other kinds are left out: the tallies (step count, patches left, fault
/// step), the detectors, which feed a shut gate only, the stream, which a condition without
/// random draws never advances, the escape strategies' state, which only a row that is not
/// deterministic() reads, and the step's outputs (the field at the sensors, taste, turn, net
/// inputs).
class FixedPointKey {
 public:
  /// Takes the key of `state`.
  void take(ForagerState& state);
  /// Whether `state` has the bits of the key taken last.
  bool matches(ForagerState& state) const;

 private:
  std::vector<std::uint64_t> bits_;
};

/// `count` (>= 1) steps of a reactive trial at a fixed point (a state whose step left every
/// field it reads with the same bits, so that every later step writes the same outputs): the
/// detectors observe the same sample `count` times and the steps are counted. The same bits as
/// stepping. (The recurrence detector runs only for conditions whose gate it feeds, none of them
/// deterministic: its state stays as it is, as the step leaves it.)
void repeat_fixed_point(const ForagerModel& model, ForagerState& state, long long count);

}  // namespace unstuck
