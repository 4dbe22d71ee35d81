#include "unstuck/ctrnn.hpp"

#include <bit>
#include <cassert>
#include <cmath>
#include <cstdint>

#include "unstuck/portable_math.hpp"
#include "unstuck/random.hpp"

#include "unstuck/error.hpp"

namespace unstuck {

namespace ctrnn_scalar {
// The width-1 instance of the network update the forager's step runs on every lane width.
#define UNSTUCK_LANES_ISA 0
#include "lanes/isa_begin.inl"
template <int W>
struct LaneVectors;
#include "lanes/ops.inl"
#include "lanes/ctrnn.inl"
#include "lanes/isa_end.inl"
}  // namespace ctrnn_scalar

Ctrnn::Ctrnn(const NetworkDef& def, double dt) : def_(def) {
  if (def.neurons.empty()) throw InvalidInput("network.neurons: expected at least one neuron");
  for (std::size_t i = 0; i < def.neurons.size(); ++i) {
    const NeuronDef& n = def.neurons[i];
    const std::string key = "network.neurons[" + std::to_string(i) + "] (" + n.name + ")";
    if (n.name.empty()) throw InvalidInput(key + ".name: expected a non-empty name");
    for (std::size_t j = 0; j < i; ++j) {
      if (def.neurons[j].name == n.name)
        throw InvalidInput(key + ".name: duplicate neuron name '" + n.name + "'");
    }
    require(std::isfinite(n.time_constant) && n.time_constant > 0.0, key + ".time_constant",
            "a finite time constant > 0 s", n.time_constant);
    if (dt > 0.0) {
      require(n.time_constant >= dt, key + ".time_constant",
              "a time constant >= dt = " + std::to_string(dt) + " s (Euler stability)",
              n.time_constant);
    }
    require(std::isfinite(n.threshold), key + ".threshold", "a finite number", n.threshold);
    require(std::isfinite(n.bias), key + ".bias", "a finite number", n.bias);
    tau_inverse_.push_back(1.0 / n.time_constant);
    threshold_.push_back(n.threshold);
    bias_.push_back(n.bias);
  }
  // Validate and resolve the synapses in definition order (so the first bad one is reported).
  std::vector<unsigned> from(def.synapses.size()), to(def.synapses.size());
  for (std::size_t s = 0; s < def.synapses.size(); ++s) {
    const SynapseDef& syn = def.synapses[s];
    const std::string key = "network.synapses[" + std::to_string(s) + "]";
    require(std::isfinite(syn.weight), key + ".weight", "a finite number", syn.weight);
    try {
      from[s] = static_cast<unsigned>(index(syn.from));
      to[s] = static_cast<unsigned>(index(syn.to));
    } catch (const InvalidInput& e) {
      throw InvalidInput(key + ": " + e.what());
    }
  }
  for (std::size_t i = 0; i < def.neurons.size(); ++i) {
    Row row;
    row.to = static_cast<unsigned>(i);
    row.begin = static_cast<unsigned>(terms_.size());
    for (int gated = 0; gated < 2; ++gated) {
      if (gated == 1) row.gated = static_cast<unsigned>(terms_.size());
      for (std::size_t s = 0; s < def.synapses.size(); ++s) {
        if (to[s] == i && def.synapses[s].gated == (gated == 1))
          terms_.push_back({from[s], def.synapses[s].weight});
      }
    }
    row.end = static_cast<unsigned>(terms_.size());
    if (row.end > row.begin) rows_.push_back(row);
  }
  if (dt > 0.0) {
    dt_ = dt;
    for (double ti : tau_inverse_) dt_tau_.push_back(dt * ti);
  }
}

std::size_t Ctrnn::index(const std::string& name) const {
  for (std::size_t i = 0; i < def_.neurons.size(); ++i) {
    if (def_.neurons[i].name == name) return i;
  }
  throw InvalidInput("no neuron named '" + name + "'");
}

CtrnnState Ctrnn::make_state() const {
  CtrnnState s;
  s.v.assign(size(), 0.0);
  s.rate.resize(size());
  s.net.assign(size(), 0.0);
  for (std::size_t i = 0; i < size(); ++i) s.rate[i] = fire(0.0, threshold_[i]);
  return s;
}

void Ctrnn::step(CtrnnState& state, std::span<const double> input, double gate,
                 double dt) const {
  const std::size_t n = size();
  assert(state.v.size() == n && state.rate.size() == n && state.net.size() == n &&
         input.size() == n);
  double* net = state.net.data();
  for (std::size_t i = 0; i < n; ++i) net[i] = bias_[i] + input[i];
  ctrnn_scalar::ctrnn_synapses<1>(*this, net, state.rate.data(), gate);
  // dt / T from the table when dt is the construction's dt (the same product dt * (1 / T)).
  if (dt == dt_ && !dt_tau_.empty()) {
    const double* k = dt_tau_.data();
    ctrnn_scalar::ctrnn_euler<1>(*this, state.v.data(), state.rate.data(), net,
                                 [k](std::size_t j) { return k[j]; }, -1);
  } else {
    const double* tau_inverse = tau_inverse_.data();
    ctrnn_scalar::ctrnn_euler<1>(*this, state.v.data(), state.rate.data(), net,
                                 [dt, tau_inverse](std::size_t j) { return dt * tau_inverse[j]; },
                                 -1);
  }
}

}  // namespace unstuck
