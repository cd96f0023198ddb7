// The MPS2-AN386 image: boot banner, then the self-test when golden vectors are
// flashed (the only mode QEMU can exercise: the board has no CAN controller).
#include "arcpilot/fw/version.hpp"
#include "arcpilot/hal/mps2/semihost.hpp"
#include "image_main.hpp"

namespace arcpilot::target {

int image_main() {
  arcpilot::hal::mps2::semihost_write("ARCPILOT ");
  arcpilot::hal::mps2::semihost_write(arcpilot::fw::version());
  arcpilot::hal::mps2::semihost_write(" mps2-an386\n");
  return 0;
}

}  // namespace arcpilot::target
