// ARC (shared LSTM, actor head, critic head) and its DDPG baseline (no LSTM,
// newest observation only) with the update of SPEC §3 / paper Algorithm 2.
// All parameters are one flat vector [lstm | actor | critic], so RMSprop and
// the soft target update are single loops over contiguous memory.
#pragma once

#include <cmath>

#include "arcpilot/fw/arch.hpp"
#include "arcpilot/tools/rng.hpp"
#include "arcpilot/trainer/dense.hpp"
#include "arcpilot/trainer/hparams.hpp"
#include "arcpilot/trainer/lstm.hpp"

namespace arcpilot::trainer {

// A batch of transitions. Windows are [obs x T*B] (T = agent.steps()).
template <class S>
struct Batch {
  Mat<S> x, xn;       // window, next window
  Mat<S> a, r, done;  // [1 x B]
  void resize(Eigen::Index obs, Eigen::Index steps, Eigen::Index b) {
    x.resize(obs, steps * b);
    xn.resize(obs, steps * b);
    a.resize(1, b);
    r.resize(1, b);
    done.resize(1, b);
  }
};

// Activations and gradients of one forward/backward pass at one batch size.
template <class S>
struct Workspace {
  LstmCache<S> lstm;
  Mat<S> a1, a2, a;        // actor activations
  Mat<S> xa, c1, c2, q;    // critic input [feature; action] and activations
  Mat<S> dq, d2, d1, dxa;  // critic backward
  Mat<S> da, e2, e1, df;   // actor backward
  Mat<S> y;                // TD target
};

template <class S>
class Agent {
 public:
  using Index = Eigen::Index;

  Agent(arch::Algorithm algo, const Hyperparams& hp, tools::Rng& rng) : algo_(algo), hp_(hp) {
    const Index obs = static_cast<Index>(arch::kObsDim);
    const Index H = static_cast<Index>(arch::kHidden);
    Index off = 0;
    if (algo == arch::Algorithm::kArc) {
      lstm_ = {obs, static_cast<Index>(arch::kLstmUnits), static_cast<Index>(arch::kWindow), off};
      off += lstm_.size();
    }
    feat_ = algo == arch::Algorithm::kArc ? lstm_.units : obs;
    a1_ = {feat_, H, Act::kRelu, off};
    off += a1_.size();
    a2_ = {H, H, Act::kRelu, off};
    off += a2_.size();
    a3_ = {H, 1, Act::kTanh, off};
    off += a3_.size();
    c1_ = {feat_ + 1, H, Act::kRelu, off};
    off += c1_.size();
    c2_ = {H, H, Act::kRelu, off};
    off += c2_.size();
    c3_ = {H, 1, Act::kLinear, off};
    off += c3_.size();
    params_ = Vec<S>::Zero(off);
    init(rng);
    target_ = params_;
    grads_ = Vec<S>::Zero(off);
    ms_ = Vec<S>::Zero(off);
  }

  arch::Algorithm algo() const { return algo_; }
  bool recurrent() const { return algo_ == arch::Algorithm::kArc; }
  // Observations per sample the nets read: the window (ARC) or the newest one.
  Index steps() const { return recurrent() ? lstm_.steps : 1; }
  const Hyperparams& hparams() const { return hp_; }

  Index lstm_size() const { return recurrent() ? lstm_.size() : 0; }
  Index actor_offset() const { return a1_.off; }
  Index actor_size() const { return a1_.size() + a2_.size() + a3_.size(); }
  Index critic_offset() const { return c1_.off; }
  Index critic_size() const { return c1_.size() + c2_.size() + c3_.size(); }
  Index policy_params() const { return lstm_size() + actor_size(); }
  Index value_params() const { return lstm_size() + critic_size(); }

  Vec<S>& params() { return params_; }
  const Vec<S>& params() const { return params_; }
  Vec<S>& target() { return target_; }
  const Vec<S>& grads() const { return grads_; }
  const Lstm<S>& lstm() const { return lstm_; }
  const Dense<S>& actor_layer(int i) const { return i == 0 ? a1_ : i == 1 ? a2_ : a3_; }

  // pi(x) with the online parameters; x is [obs x steps*B].
  const Mat<S>& act(const Mat<S>& x, Workspace<S>& w) const {
    const Mat<S>& f = feature(params_.data(), x, w);
    actor_forward(params_.data(), f, w);
    return w.a;
  }

  // Q(x, a) with the online parameters.
  const Mat<S>& value(const Mat<S>& x, const Mat<S>& a, Workspace<S>& w) const {
    const Mat<S>& f = feature(params_.data(), x, w);
    critic_forward(params_.data(), f, a, w);
    return w.q;
  }

  // y = r + gamma (1 - done) Q'(x', pi'(x')), from the target networks.
  void td_target(const Batch<S>& b, Workspace<S>& tw) const {
    const S* p = target_.data();
    const Mat<S>& f = feature(p, b.xn, tw);
    actor_forward(p, f, tw);
    critic_forward(p, f, tw.a, tw);
    tw.y.resize(1, b.r.cols());
    tw.y.array() = b.r.array() + S(hp_.gamma) * (S(1) - b.done.array()) * tw.q.array();
  }

  // Critic loss mean (Q - y)^2 at the online parameters, y from td_target();
  // grads() = its gradient over LSTM and critic head (actor part zero).
  S critic_loss(const Batch<S>& b, const Mat<S>& y, Workspace<S>& w) {
    grads_.setZero();
    const S* p = params_.data();
    const Mat<S>& f = feature(p, b.x, w);
    critic_forward(p, f, b.a, w);
    const auto B = static_cast<S>(b.a.cols());
    w.dq = w.q - y;
    const S loss = w.dq.squaredNorm() / B;
    w.dq *= S(2) / B;
    critic_backward(p, grads_.data(), w);
    if (recurrent()) {
      w.df = w.dxa.topRows(feat_);
      lstm_.backward(p, grads_.data(), b.x, w.lstm, w.df);
    }
    return loss;
  }

  // Actor loss -mean Q(h, pi(h)); grads() = its gradient over the actor head
  // only. keep_lstm_grad adds the LSTM's part (the update discards it; tests
  // use it to check the chain through the critic into the LSTM).
  S actor_loss(const Batch<S>& b, Workspace<S>& w, bool keep_lstm_grad = false) {
    grads_.setZero();
    const S* p = params_.data();
    const Mat<S>& f = feature(p, b.x, w);
    actor_forward(p, f, w);
    critic_forward(p, f, w.a, w);
    const auto B = static_cast<S>(b.a.cols());
    const S loss = -w.q.sum() / B;
    w.dq.setConstant(1, b.a.cols(), S(-1) / B);
    critic_backward(p, nullptr, w);
    w.da = w.dxa.bottomRows(1);
    const bool lstm_grad = keep_lstm_grad && recurrent();
    actor_backward(p, grads_.data(), f, w, lstm_grad);
    if (lstm_grad) {
      // The critic's dQ/dh path plus the actor's: both reach h.
      w.df += w.dxa.topRows(feat_);
      lstm_.backward(p, grads_.data(), b.x, w.lstm, w.df);
    }
    return loss;
  }

  // One step of Algorithm 2: critic (+LSTM), then actor on the updated critic,
  // then the soft target update.
  void update(const Batch<S>& b, Workspace<S>& w, Workspace<S>& tw) {
    td_target(b, tw);
    critic_loss(b, tw.y, w);
    rmsprop(0, lstm_size());
    rmsprop(critic_offset(), critic_size());
    actor_loss(b, w);
    rmsprop(actor_offset(), actor_size());
    const S tau = S(hp_.tau);
    target_ = tau * params_ + (S(1) - tau) * target_;
  }

 private:
  const Mat<S>& feature(const S* p, const Mat<S>& x, Workspace<S>& w) const {
    return recurrent() ? lstm_.forward(p, x, w.lstm) : x;
  }
  void actor_forward(const S* p, const Mat<S>& f, Workspace<S>& w) const {
    a1_.forward(p, f, w.a1);
    a2_.forward(p, w.a1, w.a2);
    a3_.forward(p, w.a2, w.a);
  }
  void critic_forward(const S* p, const Mat<S>& f, const Mat<S>& a, Workspace<S>& w) const {
    w.xa.resize(feat_ + 1, f.cols());
    w.xa.topRows(feat_) = f;
    w.xa.bottomRows(1) = a;
    c1_.forward(p, w.xa, w.c1);
    c2_.forward(p, w.c1, w.c2);
    c3_.forward(p, w.c2, w.q);
  }
  // Needs w.dq; leaves dL/d[feature; action] in w.dxa.
  void critic_backward(const S* p, S* g, Workspace<S>& w) const {
    c3_.backward(p, g, w.c2, w.q, w.dq, &w.d2);
    c2_.backward(p, g, w.c1, w.c2, w.d2, &w.d1);
    c1_.backward(p, g, w.xa, w.c1, w.d1, &w.dxa);
  }
  // Needs w.da; leaves dL/dfeature in w.df when want_df.
  void actor_backward(const S* p, S* g, const Mat<S>& f, Workspace<S>& w, bool want_df) const {
    a3_.backward(p, g, w.a2, w.a, w.da, &w.e2);
    a2_.backward(p, g, w.a1, w.a2, w.e2, &w.e1);
    a1_.backward(p, g, f, w.a1, w.e1, want_df ? &w.df : nullptr);
  }

  // Keras RMSprop: ms = rho ms + (1 - rho) g^2; p -= lr g / (sqrt(ms) + eps).
  void rmsprop(Index off, Index n) {
    if (n == 0) return;
    const S rho = S(hp_.rho), lr = S(hp_.lr), eps = S(hp_.eps);
    auto g = grads_.segment(off, n).array();
    auto m = ms_.segment(off, n).array();
    m = rho * m + (S(1) - rho) * g.square();
    params_.segment(off, n).array() -= lr * g / (m.sqrt() + eps);
  }

  // Keras defaults: glorot-uniform kernels, zero biases; LSTM recurrent kernel
  // orthogonal, forget-gate bias 1.
  void init(tools::Rng& rng) {
    S* p = params_.data();
    auto glorot = [&](auto m, Index fan_in, Index fan_out) {
      const double lim = std::sqrt(6.0 / static_cast<double>(fan_in + fan_out));
      for (Index j = 0; j < m.cols(); ++j)
        for (Index i = 0; i < m.rows(); ++i) m(i, j) = static_cast<S>(rng.uniform(-lim, lim));
    };
    if (recurrent()) {
      const Index u = lstm_.units;
      glorot(lstm_.Wx(p), lstm_.in, 4 * u);
      Eigen::MatrixXd n(4 * u, u);
      for (Index j = 0; j < u; ++j)
        for (Index i = 0; i < 4 * u; ++i) n(i, j) = rng.normal();
      Eigen::HouseholderQR<Eigen::MatrixXd> qr(n);
      Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(4 * u, u);
      const Eigen::MatrixXd r = qr.matrixQR().topRows(u).template triangularView<Eigen::Upper>();
      for (Index j = 0; j < u; ++j)
        if (r(j, j) < 0) q.col(j) = -q.col(j);
      lstm_.Wh(p) = q.cast<S>();
      lstm_.b(p).setZero();
      lstm_.b(p).segment(u, u).setOnes();
    }
    for (const Dense<S>* d : {&a1_, &a2_, &a3_, &c1_, &c2_, &c3_}) {
      glorot(d->W(p), d->in, d->out);
      d->b(p).setZero();
    }
  }

  arch::Algorithm algo_;
  Hyperparams hp_;
  Lstm<S> lstm_{};
  Index feat_ = 0;
  Dense<S> a1_, a2_, a3_, c1_, c2_, c3_;
  Vec<S> params_, target_, grads_, ms_;
};

}  // namespace arcpilot::trainer
