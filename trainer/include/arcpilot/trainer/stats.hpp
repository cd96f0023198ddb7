// Confidence intervals for success rates.
#pragma once

#include <cstdint>
#include <utility>

namespace arcpilot::trainer {

// Wilson score interval for k successes in n trials; z = 1.96 gives 95 %.
// n == 0 gives [0, 1].
std::pair<double, double> wilson_interval(std::uint64_t k, std::uint64_t n, double z = 1.959963984540054);

}  // namespace arcpilot::trainer
