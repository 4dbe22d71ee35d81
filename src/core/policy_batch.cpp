#include "policy_batch.hpp"

#include <stdexcept>
#include <string>

#include "forager_batch.hpp"
#include "lanes/action.hpp"

namespace unstuck {

struct PolicyBatch::Impl {
  virtual ~Impl() = default;
  virtual int lanes() const = 0;
  virtual void load(int lane, Condition condition, const ForagerState& state) = 0;
  virtual void store(int lane, ForagerState& state) const = 0;
  virtual void set_input(int lane, PolicyInput kind, bool given, double left, double right) = 0;
  virtual void step() = 0;
  virtual PolicyLane read(int lane) const = 0;
};

namespace {

template <int W>
struct BatchOf final : PolicyBatch::Impl {
  BatchOf(const ForagerModel& m, BatchCode code) : model(m), batch(m, code) {}
  int lanes() const override { return W; }
  void load(int lane, Condition condition, const ForagerState& state) override {
    batch.load(lane, condition, state);
  }
  void store(int lane, ForagerState& state) const override { batch.store(lane, state); }
  void set_input(int lane, PolicyInput kind, bool given, double left, double right) override {
    const std::int64_t mask = given ? -1 : 0;
    if (kind == PolicyInput::motors) {
      action.motors[lane] = mask;
      action.motor_left[lane] = left;
      action.motor_right[lane] = right;
    } else {
      action.currents[lane] = mask;
      action.current_left[lane] = left;
      action.current_right[lane] = right;
    }
  }
  void step() override { batch.step(&action); }
  PolicyLane read(int lane) const override {
    const LaneState<W>& s = batch.lanes();
    const SensorReading r = read_sensors<W>(model, s, lane);
    PolicyLane out;
    out.chem_left = r.chem_left;
    out.chem_right = r.chem_right;
    out.taste = r.taste;
    out.x = s.position.x[lane];
    out.y = s.position.y[lane];
    out.heading = s.heading[lane];
    out.steps = s.step[lane];
    out.patches_left = s.patches_left[lane];
    out.fault_step = s.fault_step[lane];
    out.stasis = s.stasis.sigma[lane];
    out.cyclic = s.cycle.c[lane];
    out.gate = s.gate[lane];
    double food = 0.0;
    for (std::size_t p = 0; p < s.patches.size.size(); ++p) food += s.patches.size[p][lane];
    out.food = food;
    return out;
  }

  const ForagerModel& model;
  ForagerBatch<W> batch;
  ActionLanes<W> action;
};

}  // namespace

bool PolicyBatch::supports(const ForagerModel& model, int lanes) {
  return lanes == 4 ? ForagerBatch<4>::supports(model)
                    : lanes == 8 ? ForagerBatch<8>::supports(model) : false;
}

PolicyBatch::PolicyBatch(const ForagerModel& model, int lanes, BatchCode code) {
  if (lanes == 4)
    impl_ = std::make_unique<BatchOf<4>>(model, code);
  else if (lanes == 8)
    impl_ = std::make_unique<BatchOf<8>>(model, code);
  else
    throw std::invalid_argument("PolicyBatch: lanes must be 4 or 8, got " +
                                std::to_string(lanes));
}
PolicyBatch::~PolicyBatch() = default;
PolicyBatch::PolicyBatch(PolicyBatch&&) noexcept = default;
PolicyBatch& PolicyBatch::operator=(PolicyBatch&&) noexcept = default;

int PolicyBatch::lanes() const { return impl_->lanes(); }
void PolicyBatch::load(int lane, Condition condition, const ForagerState& state) {
  impl_->load(lane, condition, state);
}
void PolicyBatch::store(int lane, ForagerState& state) const { impl_->store(lane, state); }
void PolicyBatch::set_input(int lane, PolicyInput kind, bool given, double left, double right) {
  impl_->set_input(lane, kind, given, left, right);
}
void PolicyBatch::step() { impl_->step(); }
PolicyLane PolicyBatch::read(int lane) const { return impl_->read(lane); }

}  // namespace unstuck
