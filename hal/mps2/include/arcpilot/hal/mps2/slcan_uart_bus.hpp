// The board's CanBus: SLCAN (Lawicel serial-line CAN, docs/SLCAN.md) over a
// CMSDK UART, so that a host sees the board as an SLCAN USB-CAN adapter
// (slcand + Linux's slcan driver, python-can's slcan, arcpilot's slcan:PATH).
// The channel is open at boot; C and O from the host close and reopen it.
#pragma once

#include <cstdint>

#include "arcpilot/hal/can.hpp"
#include "arcpilot/hal/clock.hpp"
#include "arcpilot/hal/mps2/cmsdk_uart.hpp"
#include "arcpilot/hal/slcan/device.hpp"

namespace arcpilot::hal::mps2 {

class SlcanUartBus final : public CanBus {
 public:
  SlcanUartBus(CmsdkUart& uart, const Clock& clock) : uart_(uart), clock_(clock) {}

  // False (counted dropped) while the host holds the channel closed or the TX ring is full.
  bool send(const CanFrame& frame) override;
  // Serves the SLCAN line until a frame the filter accepts arrives, timeout_us
  // passes, or kSlcanBytesPerReceive bytes were taken (then kTimeout).
  RxStatus receive(CanFrame& out, std::uint32_t timeout_us) override;
  CanCounters counters() const override { return counters_; }
  bool set_filter(std::uint32_t id, std::uint32_t mask) override;

  const slcan::Device& device() const { return device_; }

 private:
  CmsdkUart& uart_;
  const Clock& clock_;
  slcan::Device device_{true};
  CanFilter filter_{};
  CanCounters counters_{};
};

}  // namespace arcpilot::hal::mps2
