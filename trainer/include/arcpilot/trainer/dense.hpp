// A fully connected layer over a batch held as columns: Y = act(W X + b), X is
// [in x B]. Parameters live in a caller's flat vector (W col-major [out x in],
// then b) so that optimiser and target updates run over one contiguous array.
#pragma once

#include <Eigen/Dense>

namespace arcpilot::trainer {

template <class S>
using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
template <class S>
using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;

enum class Act { kLinear, kRelu, kTanh };

template <class S>
struct Dense {
  Eigen::Index in = 0;
  Eigen::Index out = 0;
  Act act = Act::kLinear;
  Eigen::Index off = 0;  // first parameter in the flat vector

  Eigen::Index size() const { return in * out + out; }
  Eigen::Map<const Mat<S>> W(const S* p) const { return {p + off, out, in}; }
  Eigen::Map<const Vec<S>> b(const S* p) const { return {p + off + in * out, out}; }
  Eigen::Map<Mat<S>> W(S* p) const { return {p + off, out, in}; }
  Eigen::Map<Vec<S>> b(S* p) const { return {p + off + in * out, out}; }

  template <class X>
  void forward(const S* p, const Eigen::MatrixBase<X>& x, Mat<S>& y) const {
    y.resize(out, x.cols());
    y.noalias() = W(p) * x;
    y.colwise() += b(p);
    switch (act) {
      case Act::kRelu: y = y.cwiseMax(S(0)); break;
      case Act::kTanh: y = y.array().tanh(); break;
      case Act::kLinear: break;
    }
  }

  // dy holds dL/dy on entry and dL/dz (pre-activation) on return. Adds the
  // parameter gradient to g when g is non-null; writes dL/dx to dx when non-null.
  template <class X>
  void backward(const S* p, S* g, const Eigen::MatrixBase<X>& x, const Mat<S>& y, Mat<S>& dy, Mat<S>* dx) const {
    switch (act) {
      case Act::kRelu: dy = (y.array() > S(0)).select(dy, S(0)); break;
      case Act::kTanh: dy.array() *= S(1) - y.array().square(); break;
      case Act::kLinear: break;
    }
    if (g != nullptr) {
      W(g).noalias() += dy * x.transpose();
      b(g).noalias() += dy.rowwise().sum();
    }
    if (dx != nullptr) {
      dx->resize(in, dy.cols());
      dx->noalias() = W(p).transpose() * dy;
    }
  }
};

}  // namespace arcpilot::trainer
