// Replay memory of (window, a_n, r, next window, done), a ring of fixed
// capacity. Storage is allocated once; sampling fills a preallocated batch.
#pragma once

#include <cstddef>
#include <vector>

#include "arcpilot/fw/history.hpp"
#include "arcpilot/tools/rng.hpp"
#include "arcpilot/trainer/agent.hpp"

namespace arcpilot::trainer {

class Replay {
 public:
  static constexpr std::size_t kObs = arch::kObsDim;
  static constexpr std::size_t kSteps = arch::kWindow;
  static constexpr std::size_t kWin = kObs * kSteps;

  explicit Replay(std::size_t capacity);

  void add(const fw::ObsWindow& x, float a, float r, const fw::ObsWindow& xn, bool done);
  std::size_t size() const { return size_; }
  std::size_t capacity() const { return cap_; }

  // Draws b.a.cols() transitions uniformly (with replacement). steps == 1 takes
  // the newest observation of each window only (DDPG).
  void sample(tools::Rng& rng, Eigen::Index steps, Batch<float>& b) const;

 private:
  std::size_t cap_;
  std::size_t size_ = 0;
  std::size_t next_ = 0;
  std::vector<float> x_, xn_, a_, r_, done_;
};

// Copies windows into a [obs x steps*B] matrix, sample j of step t in column
// t*B + j; steps == 1 takes the newest observation only.
void windows_to_matrix(const fw::ObsWindow* w, Eigen::Index count, Eigen::Index steps, Mat<float>& x);

}  // namespace arcpilot::trainer
