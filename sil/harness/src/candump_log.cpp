#include "arcpilot/sil/candump_log.hpp"

#include <cstdio>

#include "arcpilot/tools/error.hpp"

namespace arcpilot::sil {

std::string candump_line(const hal::CanFrame& f, std::uint64_t time_us, const std::string& iface) {
  char head[64];
  const bool ext = (f.id & hal::kCanIdExtendedFlag) != 0;
  const std::uint32_t id = f.id & (ext ? 0x1FFFFFFFu : hal::kCanStdIdMask);
  std::snprintf(head, sizeof head, ext ? "(%010llu.%06llu) %s %08X#" : "(%010llu.%06llu) %s %03X#",
                static_cast<unsigned long long>(time_us / 1000000), static_cast<unsigned long long>(time_us % 1000000),
                iface.c_str(), id);
  std::string line = head;
  if (f.id & hal::kCanIdRemoteFlag) {
    line += 'R';
    return line;
  }
  static const char* hex = "0123456789ABCDEF";
  const unsigned n = f.dlc > hal::kCanMaxDlc ? hal::kCanMaxDlc : f.dlc;
  for (unsigned i = 0; i < n; ++i) {
    line += hex[f.data[i] >> 4];
    line += hex[f.data[i] & 0xF];
  }
  return line;
}

void CandumpLog::open(const std::filesystem::path& path, std::string iface) {
  out_.open(path, std::ios::out | std::ios::trunc);
  if (!out_) throw tools::Error("cannot write " + path.string());
  iface_ = std::move(iface);
}

void CandumpLog::write(const hal::CanFrame& f, std::uint64_t time_us) {
  if (out_.is_open()) out_ << candump_line(f, time_us, iface_) << '\n';
}

}  // namespace arcpilot::sil
