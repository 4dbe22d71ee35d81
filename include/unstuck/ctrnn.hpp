// Continuous-time recurrent neural network with linear-threshold firing (the paper's neuron
// model), Euler-integrated:
//   T_i dv_i/dt = -v_i + sum_j w_ij f(v_j) + bias_i + I_i
//   f(v) = clamp(v - theta, 0, 1)
// Parameters (NetworkDef, compiled into Ctrnn) are kept apart from state (CtrnnState).
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace unstuck {

/// One neuron's parameters.
struct NeuronDef {
  std::string name;            ///< unique, non-empty
  double time_constant = 1.0;  ///< T_i [s], > 0 (and >= the step dt)
  double threshold = 0.0;      ///< firing threshold theta_i: f = 0 below it, 1 above theta_i+1
  double bias = 0.0;           ///< constant injected current (tonic drive)
  friend bool operator==(const NeuronDef&, const NeuronDef&) = default;
};

/// A synapse from neuron `from` to neuron `to`. A gated synapse's weight is multiplied by the
/// gate value passed to Ctrnn::step (the stasis/cycle gate); an ungated one is fixed.
struct SynapseDef {
  std::string from;
  std::string to;
  double weight = 0.0;
  bool gated = false;
  friend bool operator==(const SynapseDef&, const SynapseDef&) = default;
};

struct NetworkDef {
  std::vector<NeuronDef> neurons;
  std::vector<SynapseDef> synapses;
  friend bool operator==(const NetworkDef&, const NetworkDef&) = default;
};

/// The linear-threshold firing function of the paper: clamp(v − θ, 0, 1), and NaN for a NaN v.
/// (The step computes the same bits without a branch: lanes/ops.inl.)
inline double fire(double v, double threshold) {
  const double x = v - threshold;
  return x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x);
}

/// Network state: membrane potentials and the firing rates computed from them.
struct CtrnnState {
  std::vector<double> v;
  std::vector<double> rate;  ///< f(v) after the last step
  std::vector<double> net;   ///< total input current of the last step (kept for inspection)
  friend bool operator==(const CtrnnState&, const CtrnnState&) = default;
};

/// A validated network, with names resolved to indices. Immutable after construction.
class Ctrnn {
 public:
  /// Validates the definition (throws InvalidInput naming the neuron or synapse) and, if dt is
  /// given (> 0), that every time constant is >= dt, so that Euler integration is stable.
  explicit Ctrnn(const NetworkDef& def, double dt = 0.0);

  std::size_t size() const { return tau_inverse_.size(); }

  /// Index of the neuron with this name; throws InvalidInput if there is none.
  std::size_t index(const std::string& name) const;

  /// Resting state: v = 0 for every neuron.
  CtrnnState make_state() const;

  /// One Euler step of dt [s]. `input` holds the external current I_i of every neuron
  /// (size() values); `gate` multiplies every gated synapse. Allocates nothing.
  void step(CtrnnState& state, std::span<const double> input, double gate, double dt) const;

  const NetworkDef& definition() const { return def_; }

  // The compiled tables the step reads (the same for one network or a SIMD batch of them).
  // The synapses into neuron `to`: terms [begin, gated) are ungated, [gated, end) gated, each
  // group in definition order, so its input is summed in the same order as by adding its
  // synapses one by one, ungated first then gated. Only neurons with synapses have a row (the
  // others' net input is bias + input), so the loop over rows has no empty iterations.
  struct Row {
    unsigned to = 0, begin = 0, gated = 0, end = 0;
  };
  struct Term {
    unsigned from = 0;
    double weight = 0.0;
  };
  std::span<const Row> rows() const { return rows_; }
  std::span<const Term> terms() const { return terms_; }
  std::span<const double> bias() const { return bias_; }
  std::span<const double> threshold() const { return threshold_; }
  std::span<const double> tau_inverse() const { return tau_inverse_; }
  /// dt · (1 / T_i) at the construction's dt (empty if none was given).
  std::span<const double> dt_over_tau() const { return dt_tau_; }
  /// The dt given at construction (0: none).
  double dt() const { return dt_; }

 private:
  NetworkDef def_;
  std::vector<double> tau_inverse_;
  std::vector<double> threshold_;
  std::vector<double> bias_;
  double dt_ = 0.0;                 // the dt given at construction (0: none)
  std::vector<double> dt_tau_;      // dt_ * tau_inverse_[i], the Euler factor at dt_
  std::vector<Row> rows_;
  std::vector<Term> terms_;
};

}  // namespace unstuck
