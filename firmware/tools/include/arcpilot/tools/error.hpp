// The one error type of the host code (firmware/tools, sil, trainer,
// toolchain/budget): a failure caused by input or environment (a bad file, a
// missing program, a refused blob). what() is one line that names the input:
// "PATH: what", "FILE:LINE: what" or the flag. The command line catches it where
// each subcommand reports its failures. The firmware and the HAL report values
// instead (docs/ARCHITECTURE.md); a stop signal is tools::Stopped, not an Error.
#pragma once

#include <stdexcept>

namespace arcpilot::tools {

struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace arcpilot::tools
