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
  std::uint32_t tx_refused = 0;   // write() bytes that did not fit the TX ring
  std::uint32_t hw_overruns = 0;  // the UART's own RX overrun flag
};

class CmsdkUart {
 public:
  // base: the UART's registers; rx_irq: its RX line (TX is rx_irq + 1 on MPS2).
  constexpr CmsdkUart(std::uintptr_t base, std::uint32_t rx_irq) : base_(base), rx_irq_(rx_irq) {}

  void start(std::uint32_t baud);  // divisor, RX/TX and their interrupts on
  bool read(std::uint8_t& byte);   // the oldest received byte; false when none waits
  bool rx_empty() const { return rx_head_ == rx_tail_; }
  // Queues what fits of data[0, n) and returns that count; the rest is counted refused.
  std::size_t write(const char* data, std::size_t n);
  UartCounters counters() const { return counters_; }

  void on_rx_irq();  // the RX and TX interrupt handlers call these
  void on_tx_irq();

 private:
  static_assert((kUartRxRing & (kUartRxRing - 1)) == 0 && (kUartTxRing & (kUartTxRing - 1)) == 0);
  void pump_tx();  // interrupts off

  std::uintptr_t base_;
  std::uint32_t rx_irq_;
  std::uint8_t rx_[kUartRxRing] = {};
  std::uint8_t tx_[kUartTxRing] = {};
  volatile std::uint32_t rx_head_ = 0, rx_tail_ = 0;  // free-running indices
  volatile std::uint32_t tx_head_ = 0, tx_tail_ = 0;
  UartCounters counters_{};
};

// UART0 at 0x40004000, RX IRQ 0 and TX IRQ 1: the board's CAN link (-serial of QEMU's first).
CmsdkUart& uart0();

}  // namespace arcpilot::hal::mps2
