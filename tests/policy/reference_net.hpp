// Double-precision reference of the policy, written from SPEC §3 with plain
// loops, independent of the firmware's kernels.
#pragma once

#include "arcpilot/fw/policy_net.hpp"
#include "arcpilot/tools/blob_tools.hpp"

namespace reftest {

double reference_act(arcpilot::arch::Algorithm algo, const arcpilot::tools::F32Tensors& t,
                     const arcpilot::fw::ObsWindow& window);

}  // namespace reftest
