// Linux CAN transports behind hal::CanBus, chosen by one spec string:
//   socketcan:IFACE  raw SocketCAN socket (vcan0, can0, ...)
//   unix:PATH        Unix-domain socket bus for hosts without vcan (docs/PROTOCOL.md)
//   slcan:PATH       an SLCAN (Lawicel) adapter on a tty/pty or Unix stream socket (docs/SLCAN.md)
//   loopback         in-process bus; open_peer() adds endpoints to it
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "arcpilot/hal/can.hpp"

namespace arcpilot::hal::host {

class LinuxCanBus : public CanBus {
 public:
  virtual ~LinuxCanBus() = default;
  // Another participant on the same bus: a second endpoint of an in-process
  // loopback, or a new socket on the same interface or path, with its own
  // acceptance filter (open). nullptr + error on failure.
  virtual std::unique_ptr<LinuxCanBus> open_peer(std::string& error) = 0;
  // The spec string this bus was opened with.
  virtual const std::string& spec() const = 0;
};

// The bus with an open acceptance filter (CanBus::set_filter narrows it);
// nullptr with a one-line reason in `error` when the spec is malformed or the
// transport cannot be opened.
std::unique_ptr<LinuxCanBus> open_bus(std::string_view spec, std::string& error);

}  // namespace arcpilot::hal::host
