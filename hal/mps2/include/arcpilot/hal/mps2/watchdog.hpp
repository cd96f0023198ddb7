// The CMSDK APB watchdog at 0x40008000 (Arm DDI 0479C; QEMU's cmsdk-apb-watchdog,
// its interrupt wired to NMI). Started, it raises NMI after stage_ms without a
// kick and resets the system after a second stage_ms; QEMU's reset reloads the
// image, which boots afresh.
#pragma once

#include <cstdint>

namespace arcpilot::hal::mps2 {

void watchdog_start(std::uint32_t stage_ms);
void watchdog_kick();
bool watchdog_expired_once();  // the NMI stage has fired since the last kick

}  // namespace arcpilot::hal::mps2
