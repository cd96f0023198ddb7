// The flash partition holding the weight blob (a linker section on the board, an
// emulated flash file on the host). Read-only: the firmware never writes weights.
#pragma once

#include <cstdint>
#include <span>

namespace arcpilot::hal {

class WeightStorage {
 public:
  // The partition's bytes, 16-byte aligned; empty when nothing is flashed.
  virtual std::span<const std::uint8_t> weights() const = 0;

 protected:
  // Not deletable through the interface: no deleting destructor, so a bare-metal
  // image never links operator delete. Owners hold the concrete type.
  ~WeightStorage() = default;
};

}  // namespace arcpilot::hal
