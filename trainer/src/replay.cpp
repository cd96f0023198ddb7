#include "arcpilot/trainer/replay.hpp"

#include <algorithm>

namespace arcpilot::trainer {

Replay::Replay(std::size_t capacity)
    : cap_(capacity), x_(capacity * kWin), xn_(capacity * kWin), a_(capacity), r_(capacity), done_(capacity) {}

void Replay::add(const fw::ObsWindow& x, float a, float r, const fw::ObsWindow& xn, bool done) {
  float* px = x_.data() + next_ * kWin;
  float* pn = xn_.data() + next_ * kWin;
  for (std::size_t t = 0; t < kSteps; ++t) {
    std::copy(x[t].begin(), x[t].end(), px + t * kObs);
    std::copy(xn[t].begin(), xn[t].end(), pn + t * kObs);
  }
  a_[next_] = a;
  r_[next_] = r;
  done_[next_] = done ? 1.0f : 0.0f;
  next_ = (next_ + 1) % cap_;
  size_ = std::min(size_ + 1, cap_);
}

void Replay::sample(tools::Rng& rng, Eigen::Index steps, Batch<float>& b) const {
  const Eigen::Index B = b.a.cols();
  const auto first = static_cast<Eigen::Index>(kSteps) - steps;
  for (Eigen::Index j = 0; j < B; ++j) {
    const auto k = static_cast<std::size_t>(rng.uniform_int(0, static_cast<std::int64_t>(size_) - 1));
    for (Eigen::Index t = 0; t < steps; ++t) {
      const std::size_t src = k * kWin + static_cast<std::size_t>(first + t) * kObs;
      b.x.col(t * B + j) = Eigen::Map<const Eigen::VectorXf>(x_.data() + src, kObs);
      b.xn.col(t * B + j) = Eigen::Map<const Eigen::VectorXf>(xn_.data() + src, kObs);
    }
    b.a(0, j) = a_[k];
    b.r(0, j) = r_[k];
    b.done(0, j) = done_[k];
  }
}

void windows_to_matrix(const fw::ObsWindow* w, Eigen::Index count, Eigen::Index steps, Mat<float>& x) {
  x.resize(static_cast<Eigen::Index>(arch::kObsDim), steps * count);
  const auto first = static_cast<Eigen::Index>(arch::kWindow) - steps;
  for (Eigen::Index j = 0; j < count; ++j) {
    for (Eigen::Index t = 0; t < steps; ++t) {
      const auto& o = w[j][static_cast<std::size_t>(first + t)];
      x.col(t * count + j) = Eigen::Map<const Eigen::VectorXf>(o.data(), static_cast<Eigen::Index>(o.size()));
    }
  }
}

}  // namespace arcpilot::trainer
