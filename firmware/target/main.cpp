// The MPS2-AN386 image: boot (blob check), then the self-test when golden
// vectors are flashed; the board has no CAN controller, so there is no flight
// loop to run here (docs/TARGET.md).
#include "arcpilot/fw/blob.hpp"
#include "arcpilot/fw/controller.hpp"
#include "arcpilot/fw/state_machine.hpp"
#include "arcpilot/fw/version.hpp"
#include "arcpilot/hal/mps2/board.hpp"
#include "arcpilot/hal/mps2/flash_sections.hpp"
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
  if (!hal::mps2::AbsentCanBus::present())
    g_log.write(hal::LogLevel::kWarn, "CAN absent on this board; no golden vectors flashed");
  return err == fw::BlobError::kOk ? golden::kExitNoGolden : golden::kExitBlobRejected;
}

}  // namespace arcpilot::target
