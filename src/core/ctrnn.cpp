#include "unstuck/ctrnn.hpp"

#include <cassert>
#include <cmath>

#include "unstuck/error.hpp"

namespace unstuck {

namespace {
#if defined(__SSE2__)
__m128d load2(const double* p) { return _mm_loadu_pd(p); }
__m128d mul2(double a, __m128d b) { return _mm_mul_pd(_mm_set1_pd(a), b); }
#else
// Unused without SSE2 (the element-wise loops are scalar).
double load2(const double* p) { return *p; }
double mul2(double a, double b) { return a * b; }
#endif
}  // namespace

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
  double* v = state.v.data();
  double* rate = state.rate.data();
  const double* in = input.data();
  const double* bias = bias_.data();
  // net_i = bias_i + I_i + sum of w f(v_j) over its ungated synapses, then (gate w) f(v_j) over
  // its gated ones (the sums in definition order), all from the rates of the previous step.
  // The element-wise parts go two neurons at a time where SSE2 is available: packed IEEE
  // operations give each lane the bits of the scalar ones (and maxpd, minpd are fire()'s maxsd,
  // minsd lane by lane).
  std::size_t i = 0;
#if defined(__SSE2__)
  for (; i + 2 <= n; i += 2)
    _mm_storeu_pd(net + i, _mm_add_pd(_mm_loadu_pd(bias + i), _mm_loadu_pd(in + i)));
#endif
  for (; i < n; ++i) net[i] = bias[i] + in[i];
  // A row's sum is kept in a register (recomputing bias + I rather than reloading it, the same
  // operation), so that successive terms do not wait on a store and a reload.
  const Term* terms = terms_.data();
  for (const Row& row : rows_) {
    double acc = bias[row.to] + in[row.to];
    const Term* t = terms + row.begin;
    for (const Term* gated = terms + row.gated; t != gated; ++t) acc += t->weight * rate[t->from];
    for (const Term* end = terms + row.end; t != end; ++t) acc += gate * t->weight * rate[t->from];
    net[row.to] = acc;
  }
  // v += dt / T (net - v), then rate = f(v), with dt / T from the table when dt is the
  // construction's dt (the same product dt * (1 / T) either way).
  const double* threshold = threshold_.data();
  const auto euler = [&](auto dt_over_tau, auto dt_over_tau2) {
    std::size_t j = 0;
#if defined(__SSE2__)
    const __m128d zero = _mm_setzero_pd(), one = _mm_set1_pd(1.0);
    for (; j + 2 <= n; j += 2) {
      const __m128d vj = _mm_loadu_pd(v + j);
      const __m128d dv = _mm_mul_pd(dt_over_tau2(j), _mm_sub_pd(_mm_loadu_pd(net + j), vj));
      const __m128d updated = _mm_add_pd(vj, dv);
      _mm_storeu_pd(v + j, updated);
      const __m128d x = _mm_sub_pd(updated, _mm_loadu_pd(threshold + j));
      _mm_storeu_pd(rate + j, _mm_min_pd(one, _mm_max_pd(zero, x)));
    }
#else
    (void)dt_over_tau2;
#endif
    for (; j < n; ++j) {
      v[j] += dt_over_tau(j) * (net[j] - v[j]);
      rate[j] = fire(v[j], threshold[j]);
    }
  };
  if (dt == dt_ && !dt_tau_.empty()) {
    const double* k = dt_tau_.data();
    euler([k](std::size_t j) { return k[j]; },
          [k](std::size_t j) { return load2(k + j); });
  } else {
    const double* tau_inverse = tau_inverse_.data();
    euler([dt, tau_inverse](std::size_t j) { return dt * tau_inverse[j]; },
          [dt, tau_inverse](std::size_t j) { return mul2(dt, load2(tau_inverse + j)); });
  }
}

}  // namespace unstuck
