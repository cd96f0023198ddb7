// CMSDK APB UART (Arm DDI 0479C, QEMU's cmsdk-apb-uart), interrupt-driven with
// fixed rings (board_limits.hpp). Each ring has one writer per index: the RX
// ISR moves rx head, the thread rx tail; the thread moves tx head, the TX ISR
// (or write() itself, interrupts off) tx tail. Every call is O(bytes moved).
#pragma once

#include <cstddef>
#include <cstdint>

#include "arcpilot/hal/mps2/board_limits.hpp"

namespace arcpilot::hal::mps2 {

struct UartCounters {
  std::uint32_t rx_bytes = 0;     // taken from the UART into the RX ring
  std::uint32_t tx_bytes = 0;     // handed to the UART
  std::uint32_t rx_dropped = 0;   // received while the RX ring was full
  std::uint32_t tx_refused = 0;   // write() bytes refused: the whole write did not fit the TX ring
  std::uint32_t hw_overruns = 0;  // the UART's own RX overrun flag
};

class CmsdkUart {
 public:
  // All zero until start(), so that an instance lives in .bss: no 2 KiB of
  // zero rings as a .data load image in flash.
  constexpr CmsdkUart() = default;

  // base: the UART's registers; rx_irq: its RX line (TX is rx_irq + 1 on MPS2).
  // Sets the divisor and turns RX, TX and their interrupts on.
  void start(std::uintptr_t base, std::uint32_t rx_irq, std::uint32_t baud);
  bool read(std::uint8_t& byte);  // the oldest received byte; false when none waits
  bool rx_empty() const { return rx_head_ == rx_tail_; }
  // Queues all of data[0, n), or nothing (counted refused) when it does not fit:
  // a line on the wire is never cut.
  bool write(const char* data, std::size_t n);
  UartCounters counters() const { return counters_; }

  void on_rx_irq();  // the RX and TX interrupt handlers call these
  void on_tx_irq();

 private:
  static_assert((kUartRxRing & (kUartRxRing - 1)) == 0 && (kUartTxRing & (kUartTxRing - 1)) == 0);
  void pump_tx();  // interrupts off

  std::uintptr_t base_ = 0;
  std::uint32_t rx_irq_ = 0;
  std::uint8_t rx_[kUartRxRing] = {};
  std::uint8_t tx_[kUartTxRing] = {};
  volatile std::uint32_t rx_head_ = 0, rx_tail_ = 0;  // free-running indices
  volatile std::uint32_t tx_head_ = 0, tx_tail_ = 0;
  UartCounters counters_{};
};

// UART0 at 0x40004000, RX IRQ 0 and TX IRQ 1: the board's CAN link (QEMU's first -serial).
inline constexpr std::uintptr_t kUart0Base = 0x40004000u;
inline constexpr std::uint32_t kUart0RxIrq = 0;
CmsdkUart& uart0();

}  // namespace arcpilot::hal::mps2
