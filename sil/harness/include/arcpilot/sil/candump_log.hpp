// The bus traffic in candump's log format (`candump -L`), so can-utils'
// canplayer and log2asc read it: "(seconds.micros) interface ID#DATA".
// Timestamps are simulation time, so the same run gives the same log.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "arcpilot/hal/can.hpp"

namespace arcpilot::sil {

std::string candump_line(const hal::CanFrame& f, std::uint64_t time_us, const std::string& iface);

class CandumpLog {
 public:
  CandumpLog() = default;
  // Throws tools::Error when the file cannot be created.
  void open(const std::filesystem::path& path, std::string iface);
  bool is_open() const { return out_.is_open(); }
  void write(const hal::CanFrame& f, std::uint64_t time_us);
  void flush() { out_.flush(); }
  // Closes the file; false when a write failed.
  bool close() {
    if (!out_.is_open()) return true;
    out_.close();
    return static_cast<bool>(out_);
  }

 private:
  std::ofstream out_;
  std::string iface_;
};

}  // namespace arcpilot::sil
