#include "arcpilot/hal/mps2/slcan_uart_bus.hpp"

#include "arcpilot/hal/mps2/board_limits.hpp"
#include "arcpilot/hal/mps2/wake_timer.hpp"
#include "arcpilot/hal/slcan/codec.hpp"

namespace arcpilot::hal::mps2 {

bool SlcanUartBus::send(const CanFrame& frame) {
  char text[slcan::kFrameTextMax];
  const std::size_t n = device_.open() ? slcan::encode_frame(frame, text, sizeof text) : 0;
  if (n == 0 || !uart_.write(text, n)) {
    ++counters_.dropped;
    return false;
  }
  ++counters_.tx;
  return true;
}

RxStatus SlcanUartBus::receive(CanFrame& out, std::uint32_t timeout_us) {
  const std::uint64_t deadline = clock_.now_us() + timeout_us;
  std::size_t taken = 0;
  for (;;) {
    std::uint8_t byte = 0;
    while (taken < kSlcanBytesPerReceive && uart_.read(byte)) {
      ++taken;
      char reply[slcan::kReplyMax];
      CanFrame frame{};
      bool ready = false;
      const std::size_t n = device_.feed(byte, reply, sizeof reply, frame, ready);
      if (n != 0 && !uart_.write(reply, n)) ++counters_.errors;
      if (ready && filter_.accepts(frame)) {
        out = frame;
        ++counters_.rx;
        return RxStatus::kFrame;
      }
    }
    if (taken >= kSlcanBytesPerReceive || clock_.now_us() >= deadline) return RxStatus::kTimeout;
    sleep_unless([this] { return !uart_.rx_empty(); });
  }
}

bool SlcanUartBus::set_filter(std::uint32_t id, std::uint32_t mask) {
  const CanFilter f{id, mask};
  if (!f.valid()) return false;
  filter_ = f;
  return true;
}

}  // namespace arcpilot::hal::mps2
