#include "arcpilot/hal/mps2/cmsdk_uart.hpp"

#include "arcpilot/hal/mps2/mmio.hpp"

namespace arcpilot::hal::mps2 {
namespace {

constexpr std::uintptr_t kData = 0x000, kState = 0x004, kCtrl = 0x008, kIntStatus = 0x00C, kBaudDiv = 0x010;
constexpr std::uint32_t kStateTxFull = 1u << 0, kStateRxFull = 1u << 1, kStateRxOverrun = 1u << 3;
constexpr std::uint32_t kCtrlTxEn = 1u << 0, kCtrlRxEn = 1u << 1, kCtrlTxInt = 1u << 2, kCtrlRxInt = 1u << 3;
constexpr std::uint32_t kIntTx = 1u << 0, kIntRx = 1u << 1;
constexpr std::uint32_t kMinBaudDiv = 16;  // the TRM's lower bound

}  // namespace

void CmsdkUart::start(std::uintptr_t base, std::uint32_t rx_irq, std::uint32_t baud) {
  base_ = base;
  rx_irq_ = rx_irq;
  std::uint32_t div = baud == 0 ? kMinBaudDiv : kCoreClockHz / baud;
  if (div < kMinBaudDiv) div = kMinBaudDiv;
  mmio(base_ + kCtrl) = 0;
  mmio(base_ + kBaudDiv) = div;
  mmio(base_ + kIntStatus) = kIntTx | kIntRx;
  mmio(base_ + kCtrl) = kCtrlTxEn | kCtrlRxEn | kCtrlTxInt | kCtrlRxInt;
  nvic_enable(rx_irq_);
  nvic_enable(rx_irq_ + 1);
}

bool CmsdkUart::read(std::uint8_t& byte) {
  const std::uint32_t tail = rx_tail_;
  if (tail == rx_head_) return false;
  byte = rx_[tail & (kUartRxRing - 1)];
  rx_tail_ = tail + 1;
  return true;
}

bool CmsdkUart::write(const char* data, std::size_t n) {
  const IrqGuard guard;
  if (n > kUartTxRing - (tx_head_ - tx_tail_)) {
    counters_.tx_refused += static_cast<std::uint32_t>(n);
    return false;
  }
  for (std::size_t i = 0; i < n; ++i) {
    tx_[tx_head_ & (kUartTxRing - 1)] = static_cast<std::uint8_t>(data[i]);
    tx_head_ = tx_head_ + 1;
  }
  pump_tx();
  return true;
}

void CmsdkUart::pump_tx() {
  // The UART holds one byte; the TX interrupt asks for the next.
  if (tx_tail_ != tx_head_ && (mmio(base_ + kState) & kStateTxFull) == 0) {
    mmio(base_ + kData) = tx_[tx_tail_ & (kUartTxRing - 1)];
    tx_tail_ = tx_tail_ + 1;
    ++counters_.tx_bytes;
  }
}

void CmsdkUart::on_rx_irq() {
  mmio(base_ + kIntStatus) = kIntRx;
  if ((mmio(base_ + kState) & kStateRxOverrun) != 0) {
    mmio(base_ + kState) = kStateRxOverrun;  // write one to clear
    ++counters_.hw_overruns;
  }
  if ((mmio(base_ + kState) & kStateRxFull) == 0) return;
  const auto byte = static_cast<std::uint8_t>(mmio(base_ + kData));
  const std::uint32_t head = rx_head_;
  if (head - rx_tail_ >= kUartRxRing) {
    ++counters_.rx_dropped;
    return;
  }
  rx_[head & (kUartRxRing - 1)] = byte;
  rx_head_ = head + 1;
  ++counters_.rx_bytes;
}

void CmsdkUart::on_tx_irq() {
  mmio(base_ + kIntStatus) = kIntTx;
  pump_tx();
}

namespace {
CmsdkUart g_uart0;
}  // namespace

CmsdkUart& uart0() { return g_uart0; }

}  // namespace arcpilot::hal::mps2
