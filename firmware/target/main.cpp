// The MPS2-AN386 image: boot (blob check); then the self-test when golden
// vectors are flashed (a boot-time option, docs/TARGET.md), else the flight
// loop: the same FlightApp as arcpilot-fw, over SLCAN on UART0, kicked into
// FAILSAFE by a silent bus and reset by the watchdog if it hangs.
#include "arcpilot/fw/blob.hpp"
#include "arcpilot/fw/controller.hpp"
#include "arcpilot/fw/flight_app.hpp"
#include "arcpilot/fw/state_machine.hpp"
#include "arcpilot/fw/version.hpp"
#include "arcpilot/hal/mps2/board.hpp"
#include "arcpilot/hal/mps2/board_limits.hpp"
#include "arcpilot/hal/mps2/cmsdk_uart.hpp"
#include "arcpilot/hal/mps2/flash_sections.hpp"
#include "arcpilot/hal/mps2/slcan_uart_bus.hpp"
#include "arcpilot/hal/mps2/stack_paint.hpp"
#include "arcpilot/hal/mps2/wake_timer.hpp"
#include "arcpilot/hal/mps2/watchdog.hpp"
#include "arcpilot/target/golden_format.hpp"
#include "image_main.hpp"
#include "selftest.hpp"
#include "text_out.hpp"

namespace arcpilot::target {
namespace {
hal::mps2::SysTickClock g_clock;
hal::mps2::SectionWeightStorage g_storage;
hal::mps2::SemihostLog g_log;
fw::Controller g_controller{&g_clock};
hal::mps2::SlcanUartBus g_bus{hal::mps2::uart0(), g_clock};
fw::FlightApp g_app{g_bus, g_clock, g_log, g_controller};

constexpr std::uint32_t kStackCheckPolls = 256;

[[noreturn]] void fly() {
  hal::mps2::uart0().start(hal::mps2::kUart0Base, hal::mps2::kUart0RxIrq, hal::mps2::kUartBaud);
  hal::mps2::wake_timer_start(hal::mps2::kWakeTickUs);
  hal::mps2::watchdog_start(hal::mps2::kWatchdogStageMs);
  emit(fw::TextLine{}.str("FLY bus=slcan uart0 baud=").dec(hal::mps2::kUartBaud));
  (void)g_app.init(g_storage.weights());  // logs its verdict; a refused blob keeps BOOT on the bus
  // The superloop, the one loop without a bound: each poll() is bounded
  // (FlightApp), and a poll that never returns is the watchdog's to end.
  std::size_t stack_reported = 0;
  for (std::uint32_t polls = 0;; ++polls) {
    g_app.poll();
    hal::mps2::watchdog_kick();
    // The painted high-water mark in flight, printed when it grows. Scanning the
    // paint costs ~1,600 instructions, so only every kStackCheckPolls polls.
    if (polls % kStackCheckPolls == 0) {
      const std::size_t used = hal::mps2::stack_used_bytes();
      if (used > stack_reported) {
        stack_reported = used;
        emit(fw::TextLine{}.str("STACK used=").dec(used).str(" size=").dec(hal::mps2::stack_size_bytes()));
      }
    }
  }
}

}  // namespace

int image_main() {
  emit(fw::TextLine{}.str("ARCPILOT ").str(fw::version()).str(" mps2-an386"));
  const fw::BlobError err = g_controller.init(g_storage.weights());
  const auto& st = g_controller.status();
  emit(fw::TextLine{}
           .str("BOOT blob=")
           .str(fw::blob_error_name(err))
           .str(" crc=")
           .hex(st.blob_crc)
           .str(" state=")
           .str(fw::state_name(st.state)));
  if (err != fw::BlobError::kOk) g_log.write(hal::LogLevel::kError, fw::blob_error_message(err));

  const int code = run_selftest(g_controller, hal::mps2::golden_window());
  if (code != golden::kExitNoGolden) return code;
  fly();
}

}  // namespace arcpilot::target
