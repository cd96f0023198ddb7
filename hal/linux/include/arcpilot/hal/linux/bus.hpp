// Linux CAN transports behind hal::CanBus, chosen by one spec string:
//   socketcan:IFACE  raw SocketCAN socket (vcan0, can0, ...)
//   unix:PATH        Unix-domain socket bus for hosts without vcan (docs/PROTOCOL.md)
//   loopback         in-process bus; open_peer() adds endpoints to it
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "arcpilot/hal/can.hpp"

namespace arcpilot::hal::host {

// Receive filter, applied in the kernel where the transport has one: a frame is
// delivered when (id & mask) == (filter_id & mask). mask 0 accepts everything.
// Extended and remote frames never match a non-zero mask.
struct BusOptions {
  std::uint32_t filter_id = 0;
  std::uint32_t filter_mask = 0;
};

class LinuxCanBus : public CanBus {
 public:
  virtual ~LinuxCanBus() = default;
  // Another participant on the same bus: a second endpoint of an in-process
  // loopback, or a new socket on the same interface or path, with its own filter.
  // nullptr + error on failure.
  virtual std::unique_ptr<LinuxCanBus> open_peer(std::string& error, const BusOptions& options = {}) = 0;
  // The spec string this bus was opened with.
  virtual const std::string& spec() const = 0;
};

// nullptr with a one-line reason in `error` when the spec is malformed or the
// transport cannot be opened.
std::unique_ptr<LinuxCanBus> open_bus(std::string_view spec, std::string& error, const BusOptions& options = {});

// True when the options' filter accepts this frame (used by backends without a kernel filter).
bool filter_accepts(const BusOptions& options, const CanFrame& frame);

}  // namespace arcpilot::hal::host
