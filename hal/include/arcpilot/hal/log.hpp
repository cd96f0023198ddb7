// A line-oriented log sink (stderr on the host, semihosting or UART on the board).
#pragma once

#include <cstdint>

namespace arcpilot::hal {

enum class LogLevel : std::uint8_t { kError = 0, kWarn = 1, kInfo = 2, kDebug = 3 };

inline constexpr const char* log_level_name(LogLevel level) {
  switch (level) {
    case LogLevel::kError: return "error";
    case LogLevel::kWarn: return "warn";
    case LogLevel::kInfo: return "info";
    case LogLevel::kDebug: return "debug";
  }
  return "?";
}

class Log {
 public:
  // One line without its newline; the sink adds prefix and newline.
  virtual void write(LogLevel level, const char* line) = 0;

 protected:
  // Not deletable through the interface: no deleting destructor, so a bare-metal
  // image never links operator delete. Owners hold the concrete type.
  ~Log() = default;
};

}  // namespace arcpilot::hal
