#include "reference_net.hpp"

#include <cmath>
#include <vector>

namespace reftest {

using arcpilot::arch::Tensor;

namespace {
const std::vector<float>& T(const arcpilot::tools::F32Tensors& t, Tensor k) { return t[static_cast<std::size_t>(k)]; }

std::vector<double> dense(const std::vector<float>& w, const std::vector<float>& b, const std::vector<double>& x,
                          bool relu) {
  const std::size_t out = b.size(), in = x.size();
  std::vector<double> y(out);
  for (std::size_t j = 0; j < out; ++j) {
    double s = b[j];
    for (std::size_t i = 0; i < in; ++i) s += double{w[j * in + i]} * x[i];
    y[j] = relu ? std::max(0.0, s) : s;
  }
  return y;
}
double sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }
}  // namespace

double reference_act(arcpilot::arch::Algorithm algo, const arcpilot::tools::F32Tensors& t,
                     const arcpilot::fw::ObsWindow& window) {
  constexpr std::size_t U = arcpilot::arch::kLstmUnits, D = arcpilot::arch::kObsDim;
  std::vector<double> feat;
  if (algo == arcpilot::arch::Algorithm::kArc) {
    std::vector<double> h(U, 0.0), c(U, 0.0);
    const auto& wx = T(t, Tensor::kLstmWx);
    const auto& wh = T(t, Tensor::kLstmWh);
    const auto& b = T(t, Tensor::kLstmB);
    for (const auto& o : window) {
      std::vector<double> z(4 * U);
      for (std::size_t r = 0; r < 4 * U; ++r) {
        double s = b[r];
        for (std::size_t i = 0; i < D; ++i) s += double{wx[r * D + i]} * o[i];
        for (std::size_t i = 0; i < U; ++i) s += double{wh[r * U + i]} * h[i];
        z[r] = s;
      }
      for (std::size_t j = 0; j < U; ++j) {
        const double ig = sigmoid(z[j]), fg = sigmoid(z[U + j]), g = std::tanh(z[2 * U + j]),
                     og = sigmoid(z[3 * U + j]);
        c[j] = fg * c[j] + ig * g;
        h[j] = og * std::tanh(c[j]);
      }
    }
    feat = h;
  } else {
    feat.assign(window.back().begin(), window.back().end());
  }
  const auto y1 = dense(T(t, Tensor::kDense1W), T(t, Tensor::kDense1B), feat, true);
  const auto y2 = dense(T(t, Tensor::kDense2W), T(t, Tensor::kDense2B), y1, true);
  const auto y3 = dense(T(t, Tensor::kDense3W), T(t, Tensor::kDense3B), y2, false);
  return std::tanh(y3[0]);
}

}  // namespace reftest
