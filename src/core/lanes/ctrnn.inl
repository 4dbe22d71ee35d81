// Ctrnn::step written once for every lane width (ctrnn.cpp's step is its width-1 instance; the
// forager's step runs it on one agent or W lanes). Included after ops.inl, in the same namespace.

/// The synapses: net_i += Σ w f(v_j) over neuron i's ungated synapses, then (gate w) f(v_j) over
/// its gated ones, each group in definition order, from the previous step's rates. `net` holds
/// bias_i + I_i on entry (the same sum the row starts from).
template <int W>
UNSTUCK_STAGE inline void ctrnn_synapses(const Ctrnn& network,
                                         typename Ops<W>::Real* net,
                                         const typename Ops<W>::Real* rate,
                                         typename Ops<W>::Real gate) {
  using Real = typename Ops<W>::Real;
  const Ctrnn::Term* terms = network.terms().data();
  for (const Ctrnn::Row& row : network.rows()) {
    // The row's sum stays in a register, so that successive terms do not wait on a store.
    Real acc = net[row.to];
    const Ctrnn::Term* t = terms + row.begin;
    for (const Ctrnn::Term* gated = terms + row.gated; t != gated; ++t)
      acc += t->weight * rate[t->from];
    for (const Ctrnn::Term* end = terms + row.end; t != end; ++t)
      acc += gate * t->weight * rate[t->from];
    net[row.to] = acc;
  }
}

/// Euler: v_i += dt_over_tau(i) · (net_i − v_i), rate_i = f(v_i), where `on` is set. Returns the
/// bits in which some neuron's v changed (0 where none did).
template <int W, class DtOverTau>
UNSTUCK_STAGE inline typename Ops<W>::Bits ctrnn_euler(
    const Ctrnn& network, typename Ops<W>::Real* v, typename Ops<W>::Real* rate,
    const typename Ops<W>::Real* net, DtOverTau dt_over_tau, typename Ops<W>::Int on) {
  using O = Ops<W>;
  using Real = typename O::Real;
  typename O::Bits moved{};
  const double* threshold = network.threshold().data();
  const std::size_t n = network.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Real updated = v[i] + dt_over_tau(i) * (net[i] - v[i]);
    moved |= O::bits(updated) ^ O::bits(v[i]);
    v[i] = O::select(on, updated, v[i]);
    rate[i] = O::select(on, O::fire(updated, threshold[i]), rate[i]);
  }
  return moved;
}
