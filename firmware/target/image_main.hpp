// Entry of the image after reset set-up (C++ forbids calling ::main).
#pragma once

namespace arcpilot::target {
int image_main();  // returns the semihosting exit code
}  // namespace arcpilot::target
