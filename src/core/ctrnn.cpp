#include "unstuck/ctrnn.hpp"

#include <cassert>
#include <cmath>

#include "unstuck/error.hpp"

namespace unstuck {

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
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) first_gated_ = from_.size();
    for (std::size_t s = 0; s < def.synapses.size(); ++s) {
      const SynapseDef& syn = def.synapses[s];
      if (syn.gated != (pass == 1)) continue;
      const std::string key = "network.synapses[" + std::to_string(s) + "]";
      require(std::isfinite(syn.weight), key + ".weight", "a finite number", syn.weight);
      try {
        from_.push_back(static_cast<unsigned>(index(syn.from)));
        to_.push_back(static_cast<unsigned>(index(syn.to)));
      } catch (const InvalidInput& e) {
        throw InvalidInput(key + ": " + e.what());
      }
      weight_.push_back(syn.weight);
    }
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
  const double* rate = state.rate.data();
  for (std::size_t i = 0; i < n; ++i) net[i] = bias_[i] + input[i];
  for (std::size_t s = 0; s < first_gated_; ++s) net[to_[s]] += weight_[s] * rate[from_[s]];
  for (std::size_t s = first_gated_; s < from_.size(); ++s)
    net[to_[s]] += gate * weight_[s] * rate[from_[s]];
  for (std::size_t i = 0; i < n; ++i) {
    state.v[i] += dt * tau_inverse_[i] * (net[i] - state.v[i]);
    state.rate[i] = fire(state.v[i], threshold_[i]);
  }
}

}  // namespace unstuck
