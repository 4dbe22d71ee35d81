// Ctrnn: Euler integration of T dv/dt = -v + sum w f(v_j) + bias + I, linear-threshold firing,
// gated synapses, and validation of network definitions.
#include "invalid_message.hpp"
#include "unstuck/ctrnn.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "unstuck/error.hpp"

namespace unstuck {
namespace {

NetworkDef lone(double tau, double threshold = 0.0, double bias = 0.0) {
  NetworkDef def;
  def.neurons = {{"N", tau, threshold, bias}};
  return def;
}

using unstuck::testing::invalid_message;

TEST(Ctrnn, LoneNeuronRelaxesAsExactDiscreteSolutionAndExponential) {
  for (const double tau : {0.5, 1.0, 3.0}) {
    for (const double dt : {0.001, 0.01, 0.1}) {
      const Ctrnn net(lone(tau), dt);
      CtrnnState s = net.make_state();
      const double v0 = 0.8;
      s.v[0] = v0;
      const std::vector<double> input(1, 0.0);
      const int steps = static_cast<int>(std::lround(3.0 * tau / dt));
      for (int k = 1; k <= steps; ++k) {
        net.step(s, input, 0.0, dt);
        // Euler on dv/dt = -v/T is exactly v_k = v0 (1 - dt/T)^k.
        const double discrete = v0 * std::pow(1.0 - dt / tau, k);
        EXPECT_NEAR(s.v[0], discrete, 1e-12 * v0) << "tau " << tau << " dt " << dt << " k " << k;
        // Its global error against exp(-t/T) is O(dt): |(1-h)^k - e^{-kh}| <= k h^2 / 2 · e^{-kh} (1+h)
        // bounded crudely by t/T · (dt/T) / 2 · e^{-t/T} · 2.
        const double t = k * dt;
        const double exact = v0 * std::exp(-t / tau);
        const double bound = v0 * (t / tau) * (dt / tau) * std::exp(-t / tau) + 1e-15;
        EXPECT_LE(std::abs(s.v[0] - exact), bound) << "tau " << tau << " dt " << dt << " k " << k;
        EXPECT_GE(s.v[0], 0.0);
      }
      // After 3 time constants, about e^-3 remains.
      EXPECT_NEAR(s.v[0] / v0, std::exp(-3.0), 0.2 * dt / tau + 1e-12);
    }
  }
}

TEST(Ctrnn, EulerErrorShrinksLinearlyWithStep) {
  // Halving dt halves the error at a fixed time (first-order method).
  const double tau = 1.0, t_end = 1.0;
  double previous_error = 0.0;
  for (const double dt : {0.1, 0.05, 0.025, 0.0125}) {
    const Ctrnn net(lone(tau), dt);
    CtrnnState s = net.make_state();
    s.v[0] = 1.0;
    const std::vector<double> input(1, 0.0);
    const int steps = static_cast<int>(std::lround(t_end / dt));
    for (int k = 0; k < steps; ++k) net.step(s, input, 0.0, dt);
    const double error = std::abs(s.v[0] - std::exp(-t_end / tau));
    if (previous_error > 0.0) {
      EXPECT_NEAR(previous_error / error, 2.0, 0.15);
    }
    previous_error = error;
  }
}

TEST(Ctrnn, StepInputDrivesPotentialToBiasPlusInput) {
  const double tau = 0.5, dt = 0.01;
  const Ctrnn net(lone(tau, 0.0, 0.3), dt);
  CtrnnState s = net.make_state();
  EXPECT_EQ(s.v[0], 0.0);
  const std::vector<double> input(1, 0.2);
  double previous = s.v[0];
  for (int k = 1; k <= 2000; ++k) {
    net.step(s, input, 0.0, dt);
    // Monotone approach from below, never overshooting (dt < T).
    EXPECT_GE(s.v[0], previous);
    EXPECT_LE(s.v[0], 0.5);
    if (k < 100) {
      EXPECT_GT(s.v[0], previous);
    }
    EXPECT_NEAR(s.v[0], 0.5 * (1.0 - std::pow(1.0 - dt / tau, k)), 1e-12);
    EXPECT_DOUBLE_EQ(s.net[0], 0.5);
    previous = s.v[0];
  }
  EXPECT_NEAR(s.v[0], 0.5, 1e-12);
  EXPECT_NEAR(s.rate[0], 0.5, 1e-12);
  // Removing the input relaxes it to the bias alone.
  const std::vector<double> none(1, 0.0);
  for (int k = 0; k < 2000; ++k) net.step(s, none, 0.0, dt);
  EXPECT_NEAR(s.v[0], 0.3, 1e-12);
}

TEST(Ctrnn, FireIsLinearThreshold) {
  for (const double theta : {-0.5, 0.0, 0.25, 2.0}) {
    EXPECT_EQ(fire(theta - 10.0, theta), 0.0);
    EXPECT_EQ(fire(theta - 1e-9, theta), 0.0);
    EXPECT_EQ(fire(theta, theta), 0.0);
    EXPECT_NEAR(fire(theta + 0.25, theta), 0.25, 1e-15);
    EXPECT_NEAR(fire(theta + 0.75, theta), 0.75, 1e-15);
    EXPECT_EQ(fire(theta + 1.0, theta), 1.0);
    EXPECT_EQ(fire(theta + 1e6, theta), 1.0);
    // Monotone non-decreasing and 1-Lipschitz on a grid.
    double previous = fire(theta - 2.0, theta);
    for (int i = 1; i <= 400; ++i) {
      const double v = theta - 2.0 + 0.01 * i;
      const double f = fire(v, theta);
      EXPECT_GE(f, previous);
      EXPECT_LE(f - previous, 0.01 + 1e-12);
      EXPECT_GE(f, 0.0);
      EXPECT_LE(f, 1.0);
      previous = f;
    }
  }
}

TEST(Ctrnn, RateFollowsThresholdOfEachNeuron) {
  NetworkDef def;
  def.neurons = {{"A", 1.0, 0.5, 0.0}, {"B", 1.0, -0.5, 0.0}};
  const Ctrnn net(def, 0.1);
  const CtrnnState s = net.make_state();
  EXPECT_EQ(s.rate[0], 0.0);           // f(0) with theta 0.5
  EXPECT_NEAR(s.rate[1], 0.5, 1e-15);  // f(0) with theta -0.5
}

NetworkDef pair(double weight, bool gated) {
  NetworkDef def;
  def.neurons = {{"pre", 0.1, 0.0, 0.0}, {"post", 0.1, 0.0, 0.0}};
  def.synapses = {{"pre", "post", weight, gated}};
  return def;
}

// Drives "pre" to full firing, then returns the net input into "post".
double net_into_post(const Ctrnn& net, double gate) {
  CtrnnState s = net.make_state();
  s.v[0] = 5.0;  // pre fires at 1
  s.rate[0] = fire(5.0, 0.0);
  const std::vector<double> input(2, 0.0);
  net.step(s, input, gate, 0.01);
  return s.net[1];
}

TEST(Ctrnn, SynapseAddsWeightTimesPresynapticRate) {
  const Ctrnn net(pair(0.7, false), 0.01);
  EXPECT_NEAR(net_into_post(net, 0.0), 0.7, 1e-15);
  EXPECT_NEAR(net_into_post(net, 3.0), 0.7, 1e-15);  // ungated: gate has no effect
}

TEST(Ctrnn, GatedSynapseScalesWithGate) {
  const Ctrnn net(pair(0.7, true), 0.01);
  EXPECT_EQ(net_into_post(net, 0.0), 0.0);
  for (const double gate : {0.25, 1.0, 2.0, 4.0}) {
    EXPECT_NEAR(net_into_post(net, gate), 0.7 * gate, 1e-14) << "gate " << gate;
  }
}

TEST(Ctrnn, MixedGatedAndUngatedSynapsesIntoOneNeuron) {
  NetworkDef def;
  def.neurons = {{"a", 0.1, 0.0, 0.0}, {"b", 0.1, 0.0, 0.0}, {"post", 0.1, 0.0, 0.25}};
  // Gated listed first, to check ordering does not matter.
  def.synapses = {{"a", "post", 2.0, true}, {"b", "post", -0.5, false}};
  const Ctrnn net(def, 0.01);
  CtrnnState s = net.make_state();
  s.v = {0.5, 1.0, 0.0};
  s.rate = {0.5, 1.0, 0.0};
  const std::vector<double> input{0.0, 0.0, 0.125};
  net.step(s, input, 3.0, 0.01);
  EXPECT_NEAR(s.net[2], 0.25 + 0.125 + 3.0 * 2.0 * 0.5 - 0.5 * 1.0, 1e-14);
  EXPECT_NEAR(s.v[2], 0.01 / 0.1 * s.net[2], 1e-15);
}

TEST(Ctrnn, StepUsesRatesOfThePreviousStep) {
  // Synchronous update: post sees pre's rate from before this step, not after.
  const Ctrnn net(pair(1.0, false), 0.1);
  CtrnnState s = net.make_state();
  const std::vector<double> input{10.0, 0.0};
  net.step(s, input, 0.0, 0.1);
  EXPECT_GT(s.rate[0], 0.0);
  EXPECT_EQ(s.net[1], 0.0);
  EXPECT_EQ(s.v[1], 0.0);
  net.step(s, input, 0.0, 0.1);
  EXPECT_GT(s.v[1], 0.0);
}

TEST(Ctrnn, IndexFindsNamesAndRefusesUnknown) {
  NetworkDef def;
  def.neurons = {{"A", 1.0, 0.0, 0.0}, {"B", 1.0, 0.0, 0.0}};
  const Ctrnn net(def);
  EXPECT_EQ(net.size(), 2u);
  EXPECT_EQ(net.index("A"), 0u);
  EXPECT_EQ(net.index("B"), 1u);
  const std::string m = invalid_message([&] { (void)net.index("C"); });
  EXPECT_NE(m.find("'C'"), std::string::npos) << m;
}

TEST(Ctrnn, RefusesZeroOrNegativeTimeConstantNamingTheNeuron) {
  for (const double tau : {0.0, -1.0, std::nan("")}) {
    NetworkDef def;
    def.neurons = {{"ok", 1.0, 0.0, 0.0}, {"slowpoke", tau, 0.0, 0.0}};
    const std::string m = invalid_message([&] { Ctrnn net(def); });
    ASSERT_FALSE(m.empty()) << "tau " << tau;
    EXPECT_NE(m.find("slowpoke"), std::string::npos) << m;
    EXPECT_NE(m.find("time_constant"), std::string::npos) << m;
    EXPECT_NE(m.find("neurons[1]"), std::string::npos) << m;
  }
}

TEST(Ctrnn, RefusesStepLongerThanTimeConstant) {
  NetworkDef def;
  def.neurons = {{"fast", 0.05, 0.0, 0.0}};
  const std::string m = invalid_message([&] { Ctrnn net(def, 0.1); });
  ASSERT_FALSE(m.empty());
  EXPECT_NE(m.find("fast"), std::string::npos) << m;
  EXPECT_NE(m.find("time_constant"), std::string::npos) << m;
  EXPECT_NO_THROW((Ctrnn{def, 0.05}));  // dt == T is allowed
  EXPECT_NO_THROW(Ctrnn{def});        // no dt given: no check
}

TEST(Ctrnn, RefusesUnknownSynapseEndpointNamingSynapseAndNeuron) {
  NetworkDef def;
  def.neurons = {{"A", 1.0, 0.0, 0.0}, {"B", 1.0, 0.0, 0.0}};
  def.synapses = {{"A", "B", 1.0, false}, {"A", "ghost", 1.0, true}};
  std::string m = invalid_message([&] { Ctrnn net(def); });
  EXPECT_NE(m.find("synapses[1]"), std::string::npos) << m;
  EXPECT_NE(m.find("ghost"), std::string::npos) << m;

  def.synapses = {{"phantom", "B", 1.0, false}};
  m = invalid_message([&] { Ctrnn net(def); });
  EXPECT_NE(m.find("synapses[0]"), std::string::npos) << m;
  EXPECT_NE(m.find("phantom"), std::string::npos) << m;
}

TEST(Ctrnn, RefusesDuplicateAndEmptyNames) {
  NetworkDef def;
  def.neurons = {{"A", 1.0, 0.0, 0.0}, {"B", 1.0, 0.0, 0.0}, {"A", 2.0, 0.0, 0.0}};
  std::string m = invalid_message([&] { Ctrnn net(def); });
  EXPECT_NE(m.find("duplicate"), std::string::npos) << m;
  EXPECT_NE(m.find("'A'"), std::string::npos) << m;
  EXPECT_NE(m.find("neurons[2]"), std::string::npos) << m;

  def.neurons = {{"", 1.0, 0.0, 0.0}};
  m = invalid_message([&] { Ctrnn net(def); });
  EXPECT_NE(m.find("neurons[0]"), std::string::npos) << m;
  EXPECT_NE(m.find("name"), std::string::npos) << m;
}

TEST(Ctrnn, RefusesNonFiniteParameters) {
  NetworkDef def;
  def.neurons = {{"A", 1.0, std::nan(""), 0.0}};
  EXPECT_NE(invalid_message([&] { Ctrnn net(def); }).find("threshold"), std::string::npos);
  def.neurons = {{"A", 1.0, 0.0, INFINITY}};
  EXPECT_NE(invalid_message([&] { Ctrnn net(def); }).find("bias"), std::string::npos);
  def.neurons = {{"A", 1.0, 0.0, 0.0}};
  def.synapses = {{"A", "A", std::nan(""), false}};
  const std::string m = invalid_message([&] { Ctrnn net(def); });
  EXPECT_NE(m.find("synapses[0].weight"), std::string::npos) << m;
  EXPECT_FALSE(invalid_message([] { Ctrnn net(NetworkDef{}); }).empty());
}

}  // namespace
}  // namespace unstuck
