// Gradient checks (double, central differences) for each layer and for the
// whole ARC/DDPG losses, and the paper's parameter counts.
#include <gtest/gtest.h>

#include <functional>
#include <vector>

#include "arcpilot/trainer/agent.hpp"

namespace at = arcpilot::trainer;
using arcpilot::tools::Rng;
using MatD = at::Mat<double>;
using VecD = at::Vec<double>;

namespace {

MatD random_mat(Rng& rng, Eigen::Index r, Eigen::Index c, double lo, double hi) {
  MatD m(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) m(i, j) = rng.uniform(lo, hi);
  return m;
}

// ||g - fd|| / (||g|| + ||fd||) over the checked indices.
double rel_error(const std::function<double()>& loss, double* p, const std::vector<Eigen::Index>& idx,
                 const std::function<double(Eigen::Index)>& grad) {
  const double h = 1e-6;
  double num = 0, den_g = 0, den_f = 0;
  for (const auto i : idx) {
    const double keep = p[i];
    p[i] = keep + h;
    const double lp = loss();
    p[i] = keep - h;
    const double lm = loss();
    p[i] = keep;
    const double fd = (lp - lm) / (2 * h);
    const double g = grad(i);
    num += (g - fd) * (g - fd);
    den_g += g * g;
    den_f += fd * fd;
  }
  const double den = std::sqrt(den_g) + std::sqrt(den_f);
  return den == 0 ? 0 : std::sqrt(num) / den;
}

std::vector<Eigen::Index> sample(Rng& rng, Eigen::Index off, Eigen::Index n, int k) {
  std::vector<Eigen::Index> v;
  if (n <= k) {
    for (Eigen::Index i = 0; i < n; ++i) v.push_back(off + i);
  } else {
    for (int i = 0; i < k; ++i) v.push_back(off + rng.uniform_int(0, n - 1));
  }
  return v;
}

}  // namespace

TEST(TrainerDense, GradientsMatchFiniteDifferences) {
  for (const auto act : {at::Act::kLinear, at::Act::kRelu, at::Act::kTanh}) {
    Rng rng(7);
    at::Dense<double> d{6, 5, act, 0};
    VecD p(d.size());
    for (auto& v : p) v = rng.uniform(-1, 1);
    MatD x = random_mat(rng, 6, 4, -1, 1);
    const MatD wout = random_mat(rng, 5, 4, -1, 1);
    MatD y, dy, dx;
    auto loss = [&] {
      d.forward(p.data(), x, y);
      return (y.array() * wout.array()).sum();
    };
    VecD g = VecD::Zero(d.size());
    loss();
    dy = wout;
    d.backward(p.data(), g.data(), x, y, dy, &dx);
    std::vector<Eigen::Index> all(static_cast<std::size_t>(d.size()));
    for (Eigen::Index i = 0; i < d.size(); ++i) all[static_cast<std::size_t>(i)] = i;
    EXPECT_LE(rel_error(loss, p.data(), all, [&](Eigen::Index i) { return g[i]; }), 1e-4);
    std::vector<Eigen::Index> xi(static_cast<std::size_t>(x.size()));
    for (Eigen::Index i = 0; i < x.size(); ++i) xi[static_cast<std::size_t>(i)] = i;
    const MatD dxc = dx;
    EXPECT_LE(rel_error(loss, x.data(), xi, [&](Eigen::Index i) { return dxc.data()[i]; }), 1e-4);
  }
}

TEST(TrainerLstm, GradientsMatchFiniteDifferencesThroughTheWindow) {
  Rng rng(11);
  at::Lstm<double> l{12, 20, 5, 0};
  ASSERT_EQ(l.size(), 2640);
  VecD p(l.size());
  for (auto& v : p) v = rng.uniform(-0.5, 0.5);
  const Eigen::Index B = 3;
  MatD x = random_mat(rng, 12, 5 * B, 0, 1);
  const MatD wout = random_mat(rng, 20, B, -1, 1);
  at::LstmCache<double> k;
  auto loss = [&] { return (l.forward(p.data(), x, k).array() * wout.array()).sum(); };
  loss();
  VecD g = VecD::Zero(l.size());
  l.backward(p.data(), g.data(), x, k, wout);
  std::vector<Eigen::Index> all(static_cast<std::size_t>(l.size()));
  for (Eigen::Index i = 0; i < l.size(); ++i) all[static_cast<std::size_t>(i)] = i;
  EXPECT_LE(rel_error(loss, p.data(), all, [&](Eigen::Index i) { return g[i]; }), 1e-4);
}

TEST(TrainerLstm, ZeroWeightsGiveKerasGateSemantics) {
  // With all weights zero and biases (bi, bf, bc, bo): c1 = s(bi) tanh(bc),
  // h1 = s(bo) tanh(c1), c2 = s(bf) c1 + c1.
  at::Lstm<double> l{12, 20, 2, 0};
  VecD p = VecD::Zero(l.size());
  const double bi = 0.3, bf = -0.2, bc = 0.7, bo = 0.1;
  auto b = l.b(p.data());
  b.segment(0, 20).setConstant(bi);
  b.segment(20, 20).setConstant(bf);
  b.segment(40, 20).setConstant(bc);
  b.segment(60, 20).setConstant(bo);
  auto s = [](double z) { return 1 / (1 + std::exp(-z)); };
  const MatD x = MatD::Zero(12, 2);
  at::LstmCache<double> k;
  const MatD h = l.forward(p.data(), x, k);
  const double c1 = s(bi) * std::tanh(bc);
  const double c2 = s(bf) * c1 + s(bi) * std::tanh(bc);
  EXPECT_NEAR(h(0, 0), s(bo) * std::tanh(c2), 1e-12);
}

TEST(TrainerAgent, ParameterCountsEqualThePaper) {
  Rng rng(1);
  const auto hp = *at::make_preset("paper", arcpilot::arch::Algorithm::kArc);
  at::Agent<float> arc(arcpilot::arch::Algorithm::kArc, hp, rng);
  EXPECT_EQ(arc.policy_params(), 47241);
  EXPECT_EQ(arc.value_params(), 47441);
  EXPECT_EQ(arc.policy_params(), static_cast<Eigen::Index>(arcpilot::arch::kArcPolicyParams));
  at::Agent<float> ddpg(arcpilot::arch::Algorithm::kDdpg, hp, rng);
  EXPECT_EQ(ddpg.policy_params(), static_cast<Eigen::Index>(arcpilot::arch::kDdpgPolicyParams));
  EXPECT_EQ(ddpg.value_params(), static_cast<Eigen::Index>(arcpilot::arch::kDdpgValueParams));
}

class TrainerLoss : public ::testing::TestWithParam<arcpilot::arch::Algorithm> {};

TEST_P(TrainerLoss, CriticAndActorGradientsMatchFiniteDifferences) {
  Rng rng(3);
  auto hp = *at::make_preset("paper", GetParam());
  at::Agent<double> ag(GetParam(), hp, rng);
  // Move off the initial point so that the target and online nets differ.
  for (auto& v : ag.params()) v += rng.uniform(-0.02, 0.02);
  const Eigen::Index B = 4;
  at::Batch<double> b;
  b.resize(12, ag.steps(), B);
  b.x = random_mat(rng, 12, ag.steps() * B, 0, 1);
  b.xn = random_mat(rng, 12, ag.steps() * B, 0, 1);
  b.a = random_mat(rng, 1, B, -1, 1);
  b.r = random_mat(rng, 1, B, -3, 3);
  b.done << 0, 1, 0, 0;
  at::Workspace<double> w, tw;
  ag.td_target(b, tw);
  const MatD y = tw.y;
  double* p = ag.params().data();

  ag.critic_loss(b, y, w);
  const VecD gc = ag.grads();
  auto closs = [&] { return ag.critic_loss(b, y, w); };
  auto gcf = [&](Eigen::Index i) { return gc[i]; };
  if (ag.recurrent()) {
    EXPECT_LE(rel_error(closs, p, sample(rng, 0, ag.lstm_size(), 400), gcf), 1e-4) << "critic->LSTM";
  }
  EXPECT_LE(rel_error(closs, p, sample(rng, ag.critic_offset(), ag.critic_size(), 600), gcf), 1e-4) << "critic head";
  EXPECT_EQ(gc.segment(ag.actor_offset(), ag.actor_size()).cwiseAbs().maxCoeff(), 0.0);

  ag.actor_loss(b, w);
  const VecD ga = ag.grads();
  auto aloss = [&] { return ag.actor_loss(b, w); };
  EXPECT_LE(
      rel_error(aloss, p, sample(rng, ag.actor_offset(), ag.actor_size(), 600), [&](Eigen::Index i) { return ga[i]; }),
      1e-4)
      << "actor head";
  // The update discards the actor loss's LSTM and critic gradients.
  if (ag.recurrent()) {
    EXPECT_EQ(ga.segment(0, ag.lstm_size()).cwiseAbs().maxCoeff(), 0.0);
  }
  EXPECT_EQ(ga.segment(ag.critic_offset(), ag.critic_size()).cwiseAbs().maxCoeff(), 0.0);
  if (ag.recurrent()) {
    ag.actor_loss(b, w, true);
    const VecD gl = ag.grads();
    EXPECT_LE(rel_error(aloss, p, sample(rng, 0, ag.lstm_size(), 400), [&](Eigen::Index i) { return gl[i]; }), 1e-4)
        << "actor->LSTM chain";
  }
}

TEST_P(TrainerLoss, UpdateLowersTheCriticLossOnAFixedBatch) {
  Rng rng(5);
  auto hp = *at::make_preset("paper", GetParam());
  at::Agent<float> ag(GetParam(), hp, rng);
  at::Batch<float> b;
  const Eigen::Index B = 32;
  b.resize(12, ag.steps(), B);
  b.x = random_mat(rng, 12, ag.steps() * B, 0, 1).cast<float>();
  b.xn = b.x;
  b.a = random_mat(rng, 1, B, -1, 1).cast<float>();
  b.r = random_mat(rng, 1, B, -1, 1).cast<float>();
  b.done.setOnes();  // y = r: a fixed regression target
  at::Workspace<float> w, tw;
  ag.td_target(b, tw);
  const at::Mat<float> y = tw.y;
  const float before = ag.critic_loss(b, y, w);
  for (int i = 0; i < 200; ++i) ag.update(b, w, tw);
  EXPECT_LT(ag.critic_loss(b, y, w), 0.5f * before);
}

INSTANTIATE_TEST_SUITE_P(Algos, TrainerLoss,
                         ::testing::Values(arcpilot::arch::Algorithm::kArc, arcpilot::arch::Algorithm::kDdpg),
                         [](const ::testing::TestParamInfo<arcpilot::arch::Algorithm>& pi) {
                           return std::string(arcpilot::arch::algorithm_name(pi.param));
                         });
