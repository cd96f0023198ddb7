// LSTM over a fixed window with backpropagation through time (Keras semantics:
// gates i, f, c, o stacked along rows, sigmoid gates, tanh cell, one bias per
// gate, zero initial state; the output is the last hidden state).
// Input: X [in x T*B], step t in columns t*B .. t*B+B-1.
#pragma once

#include <vector>

#include "arcpilot/trainer/dense.hpp"

namespace arcpilot::trainer {

template <class S>
struct LstmCache {
  std::vector<Mat<S>> gates;  // per step, activated [4u x B]
  std::vector<Mat<S>> c;      // c[0] = 0, c[t+1] after step t
  std::vector<Mat<S>> h;      // h[0] = 0
  std::vector<Mat<S>> tc;     // tanh(c[t+1])
  Mat<S> dz, dh, dc, tmp;

  void resize(Eigen::Index units, Eigen::Index steps, Eigen::Index batch) {
    gates.resize(static_cast<std::size_t>(steps));
    tc.resize(static_cast<std::size_t>(steps));
    c.resize(static_cast<std::size_t>(steps + 1));
    h.resize(static_cast<std::size_t>(steps + 1));
    for (auto& m : gates) m.resize(4 * units, batch);
    for (auto& m : tc) m.resize(units, batch);
    for (auto& m : c) m.resize(units, batch);
    for (auto& m : h) m.resize(units, batch);
    dz.resize(4 * units, batch);
    dh.resize(units, batch);
    dc.resize(units, batch);
    tmp.resize(units, batch);
  }
};

template <class S>
struct Lstm {
  Eigen::Index in = 0;
  Eigen::Index units = 0;
  Eigen::Index steps = 0;
  Eigen::Index off = 0;

  Eigen::Index size() const { return 4 * units * (in + units + 1); }
  Eigen::Map<const Mat<S>> Wx(const S* p) const { return {p + off, 4 * units, in}; }
  Eigen::Map<const Mat<S>> Wh(const S* p) const { return {p + off + 4 * units * in, 4 * units, units}; }
  Eigen::Map<const Vec<S>> b(const S* p) const { return {p + off + 4 * units * (in + units), 4 * units}; }
  Eigen::Map<Mat<S>> Wx(S* p) const { return {p + off, 4 * units, in}; }
  Eigen::Map<Mat<S>> Wh(S* p) const { return {p + off + 4 * units * in, 4 * units, units}; }
  Eigen::Map<Vec<S>> b(S* p) const { return {p + off + 4 * units * (in + units), 4 * units}; }

  // Returns the last hidden state (a reference into the cache).
  const Mat<S>& forward(const S* p, const Mat<S>& x, LstmCache<S>& k) const {
    const Eigen::Index B = x.cols() / steps;
    k.resize(units, steps, B);
    k.c[0].setZero();
    k.h[0].setZero();
    const Eigen::Index u = units;
    for (Eigen::Index t = 0; t < steps; ++t) {
      const auto ts = static_cast<std::size_t>(t);
      Mat<S>& z = k.gates[ts];
      z.noalias() = Wx(p) * x.middleCols(t * B, B);
      if (t > 0) z.noalias() += Wh(p) * k.h[ts];
      z.colwise() += b(p);
      auto sig = [](auto blk) { blk.array() = (S(1) + (-blk.array()).exp()).inverse(); };
      sig(z.topRows(2 * u));
      z.middleRows(2 * u, u) = z.middleRows(2 * u, u).array().tanh();
      sig(z.bottomRows(u));
      k.c[ts + 1].array() =
          z.middleRows(u, u).array() * k.c[ts].array() + z.topRows(u).array() * z.middleRows(2 * u, u).array();
      k.tc[ts] = k.c[ts + 1].array().tanh();
      k.h[ts + 1].array() = z.bottomRows(u).array() * k.tc[ts].array();
    }
    return k.h[static_cast<std::size_t>(steps)];
  }

  // Backpropagates dL/dh_T through the window; adds the parameter gradient to g.
  void backward(const S* p, S* g, const Mat<S>& x, LstmCache<S>& k, const Mat<S>& dh_last) const {
    const Eigen::Index B = x.cols() / steps;
    const Eigen::Index u = units;
    k.dh = dh_last;
    k.dc.setZero();
    for (Eigen::Index t = steps - 1; t >= 0; --t) {
      const auto ts = static_cast<std::size_t>(t);
      const Mat<S>& z = k.gates[ts];
      const auto i = z.topRows(u).array();
      const auto f = z.middleRows(u, u).array();
      const auto gc = z.middleRows(2 * u, u).array();
      const auto o = z.bottomRows(u).array();
      const auto tc = k.tc[ts].array();
      // dc_t = dc from t+1 (already through f_{t+1}) + dh * o * (1 - tanh^2 c)
      k.dc.array() += k.dh.array() * o * (S(1) - tc.square());
      k.dz.bottomRows(u).array() = k.dh.array() * tc * o * (S(1) - o);
      k.dz.topRows(u).array() = k.dc.array() * gc * i * (S(1) - i);
      k.dz.middleRows(u, u).array() = k.dc.array() * k.c[ts].array() * f * (S(1) - f);
      k.dz.middleRows(2 * u, u).array() = k.dc.array() * i * (S(1) - gc.square());
      Wx(g).noalias() += k.dz * x.middleCols(t * B, B).transpose();
      b(g).noalias() += k.dz.rowwise().sum();
      if (t > 0) {
        Wh(g).noalias() += k.dz * k.h[ts].transpose();
        k.dh.noalias() = Wh(p).transpose() * k.dz;
        k.dc.array() *= f;
      }
    }
  }
};

}  // namespace arcpilot::trainer
