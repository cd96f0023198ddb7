#include "arcpilot/sil/fault_bus.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <vector>

#include "arcpilot/fw/protocol.hpp"
#include "arcpilot/tools/error.hpp"
#include "arcpilot/world/start.hpp"

namespace arcpilot::sil {

namespace {

constexpr std::uint64_t kFaultStream = 0x4641554C5453ULL;  // "FAULTS"

[[noreturn]] void bad(const std::string& what) { throw tools::Error("--faults: " + what); }

// Built step by step: GCC 12's -Wrestrict misfires on "'" + std::string.
std::string q(std::string_view s) {
  std::string out(1, '\'');
  out.append(s).push_back('\'');
  return out;
}

std::string shortest(double v) {
  char b[32];
  const auto r = std::to_chars(b, b + sizeof b, v);
  return std::string(b, r.ptr);
}

// A probability in plain decimal: "0", "1", "0.25", ".5" (no sign, exponent, hex).
bool parse_probability(std::string_view s, double& out) {
  if (s.empty() || s.size() > 32 || std::count(s.begin(), s.end(), '.') > 1 || s == ".") return false;
  if (!std::all_of(s.begin(), s.end(), [](char c) { return (c >= '0' && c <= '9') || c == '.'; })) return false;
  return std::from_chars(s.data(), s.data() + s.size(), out).ec == std::errc{};
}

}  // namespace

std::string FaultSpec::text() const {
  std::string out;
  const auto add = [&](const char* key, const std::string& v) {
    out += out.empty() ? "" : ",";
    out += std::string(key) + "=" + v;
  };
  if (drop > 0) add("drop", shortest(drop));
  if (corrupt > 0) add("corrupt", shortest(corrupt));
  if (delay > 0) add("delay", std::to_string(delay));
  if (duplicate > 0) add("duplicate", shortest(duplicate));
  if (reorder > 0) add("reorder", shortest(reorder));
  return out.empty() ? "none" : out;
}

FaultSpec parse_fault_spec(std::string_view text) {
  FaultSpec s;
  if (text.empty() || text == "none") return s;
  const std::string all(text);
  std::vector<std::string> seen;
  std::size_t pos = 0;
  for (;;) {
    const std::size_t comma = text.find(',', pos);
    const std::string_view item =
        text.substr(pos, comma == std::string_view::npos ? std::string_view::npos : comma - pos);
    if (item.empty()) bad("empty item in " + q(all) + " (expected KEY=VALUE,KEY=VALUE)");
    const std::size_t eq = item.find('=');
    if (eq == std::string_view::npos) {
      bad(q(item) + " is not KEY=VALUE (keys: drop, corrupt, delay, duplicate, reorder)");
    }
    const std::string key(item.substr(0, eq));
    const std::string_view value = item.substr(eq + 1);
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) bad(q(key) + " given twice in " + q(all));
    seen.push_back(key);
    if (key == "delay") {
      std::uint32_t d = 0;
      const bool digits = !value.empty() && value.size() <= 9 &&
                          std::all_of(value.begin(), value.end(), [](char c) { return c >= '0' && c <= '9'; });
      if (!digits || std::from_chars(value.data(), value.data() + value.size(), d).ec != std::errc{} ||
          d > kMaxFaultDelayTicks) {
        bad("delay must be a whole number of ticks in 0.." + std::to_string(kMaxFaultDelayTicks) + ", got " + q(value));
      }
      s.delay = d;
    } else {
      double* p = key == "drop"        ? &s.drop
                  : key == "corrupt"   ? &s.corrupt
                  : key == "duplicate" ? &s.duplicate
                  : key == "reorder"   ? &s.reorder
                                       : nullptr;
      if (p == nullptr) bad("unknown key " + q(key) + " (keys: drop, corrupt, delay, duplicate, reorder)");
      if (!parse_probability(value, *p) || *p < 0 || *p > 1) {
        bad(key + " must be a probability in 0..1 (plain decimal, e.g. 0.05), got " + q(value));
      }
    }
    if (comma == std::string_view::npos) break;
    pos = comma + 1;
  }
  return s;
}

const char* fault_dir_name(FaultDir d) { return d == FaultDir::kToFirmware ? "sil_to_fw" : "fw_to_sil"; }

nlohmann::json FaultCounters::to_json() const {
  return {{"frames", frames},       {"dropped", dropped}, {"corrupted", corrupted}, {"duplicated", duplicated},
          {"reordered", reordered}, {"delayed", delayed}, {"overflow", overflow}};
}

FaultCounters& FaultCounters::operator+=(const FaultCounters& o) {
  frames += o.frames;
  dropped += o.dropped;
  corrupted += o.corrupted;
  duplicated += o.duplicated;
  reordered += o.reordered;
  delayed += o.delayed;
  overflow += o.overflow;
  return *this;
}

std::uint64_t fault_seed(std::uint64_t seed) { return world::mix_seed(seed, kFaultStream); }
std::uint64_t fault_seed(std::uint64_t seed, std::uint64_t episode) {
  return world::mix_seed(world::mix_seed(seed, kFaultStream), episode);
}

FaultBus::FaultBus(hal::CanBus& inner, const FaultSpec& spec, std::uint64_t seed)
    : inner_(inner), spec_(spec), rng_(seed) {}

void FaultBus::set_log(std::ostream* log) {
  log_ = log;
  if (log_ != nullptr) *log_ << "tick,direction,fault,id,detail\n";
}

void FaultBus::reseed(std::uint64_t seed) {
  rng_ = tools::Rng(seed);
  for (Lane& l : lanes_) {
    l.line.clear();
    l.ready.clear();
    l.has_slot = false;
  }
}

std::size_t FaultBus::in_flight(FaultDir d) const {
  const Lane& l = lanes_[static_cast<std::size_t>(d)];
  return l.line.size() + (l.has_slot ? 1u : 0u) + l.ready.size();
}

void FaultBus::note(FaultDir d, const char* kind, const hal::CanFrame& f, int detail) {
  if (log_ == nullptr) return;
  char line[96];
  std::snprintf(line, sizeof line, "%llu,%s,%s,0x%03X,", static_cast<unsigned long long>(syncs_), fault_dir_name(d),
                kind, static_cast<unsigned>(f.id));
  *log_ << line;
  if (detail >= 0) *log_ << detail;
  *log_ << '\n';
}

void FaultBus::deliver(FaultDir d, const hal::CanFrame& f) {
  if (d == FaultDir::kToFirmware) {
    if (tap_) tap_(f);
    (void)inner_.send(f);  // a full or failed bus counts in inner's own counters
    return;
  }
  Lane& l = lanes_[1];
  if (l.ready.size() >= kFaultQueueFrames) {
    ++counters_[1].overflow;
    note(d, "overflow", l.ready.front());
    l.ready.pop_front();
  }
  l.ready.push_back(f);
}

void FaultBus::emit(FaultDir d, const hal::CanFrame& f) {
  if (spec_.delay == 0) {
    deliver(d, f);
    return;
  }
  Lane& l = lanes_[static_cast<std::size_t>(d)];
  FaultCounters& c = counters_[static_cast<std::size_t>(d)];
  if (l.line.size() >= kFaultQueueFrames) {
    ++c.overflow;
    note(d, "overflow", l.line.front().frame);
    l.line.pop_front();
  }
  // A frame sent in tick n has syncs_ == n before SYNC(n) goes; one received in
  // tick n has syncs_ == n + 1 (SYNC(n) went first).
  const std::uint64_t due = syncs_ + spec_.delay + (d == FaultDir::kToFirmware ? 1u : 0u);
  l.line.push_back({f, due});
  ++c.delayed;
  note(d, "delay", f, static_cast<int>(spec_.delay));
}

void FaultBus::inject(FaultDir d, const hal::CanFrame& in) {
  Lane& l = lanes_[static_cast<std::size_t>(d)];
  FaultCounters& c = counters_[static_cast<std::size_t>(d)];
  ++c.frames;
  // Always five draws, so that the stream position depends on frames only.
  const double u_drop = rng_.uniform();
  const double u_corrupt = rng_.uniform();
  const std::uint64_t bit_draw = rng_.next_u64();
  const double u_dup = rng_.uniform();
  const double u_reorder = rng_.uniform();
  if (u_drop < spec_.drop) {
    ++c.dropped;
    note(d, "drop", in);
    return;
  }
  hal::CanFrame f = in;
  if (u_corrupt < spec_.corrupt && f.dlc > 0 && f.dlc <= hal::kCanMaxDlc) {
    const auto bit = static_cast<unsigned>(bit_draw % (8u * f.dlc));
    f.data[bit / 8] = static_cast<std::uint8_t>(f.data[bit / 8] ^ (1u << (bit % 8)));
    ++c.corrupted;
    note(d, "corrupt", f, static_cast<int>(bit));
  }
  const int copies = u_dup < spec_.duplicate ? 2 : 1;
  if (copies == 2) {
    ++c.duplicated;
    note(d, "duplicate", f);
  }
  bool hold = u_reorder < spec_.reorder;
  for (int i = 0; i < copies; ++i) {
    if (l.has_slot) {
      // Swapped: this frame overtakes the one held back.
      l.has_slot = false;
      emit(d, f);
      emit(d, l.slot);
    } else if (hold) {
      hold = false;
      l.slot = f;
      l.has_slot = true;
      ++c.reordered;
      note(d, "reorder", f);
    } else {
      emit(d, f);
    }
  }
}

void FaultBus::release() {
  for (std::size_t i = 0; i < lanes_.size(); ++i) {
    Lane& l = lanes_[i];
    while (!l.line.empty() && l.line.front().due <= syncs_) {
      const hal::CanFrame f = l.line.front().frame;
      l.line.pop_front();
      deliver(static_cast<FaultDir>(i), f);
    }
  }
}

bool FaultBus::send(const hal::CanFrame& frame) {
  if (!armed_ || !spec_.any()) {
    if (tap_) tap_(frame);
    return inner_.send(frame);
  }
  inject(FaultDir::kToFirmware, frame);
  if (frame.id == fw::proto::id::kSync) {
    ++syncs_;
    release();
  }
  return true;  // on the wire, whatever happens to it there
}

hal::RxStatus FaultBus::receive(hal::CanFrame& out, std::uint32_t timeout_us) {
  if ((!armed_ || !spec_.any()) && lanes_[1].ready.empty()) return inner_.receive(out, timeout_us);
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::microseconds(timeout_us);
  Lane& l = lanes_[1];
  for (;;) {
    if (!l.ready.empty()) {
      out = l.ready.front();
      l.ready.pop_front();
      return hal::RxStatus::kFrame;
    }
    const auto left = std::max<std::int64_t>(
        0, std::chrono::duration_cast<std::chrono::microseconds>(deadline - Clock::now()).count());
    hal::CanFrame f;
    const hal::RxStatus st = inner_.receive(f, static_cast<std::uint32_t>(left));
    if (st != hal::RxStatus::kFrame) return st;
    inject(FaultDir::kToSil, f);
  }
}

nlohmann::json FaultBus::to_json() const {
  return {{"spec", spec_.text()},
          {fault_dir_name(FaultDir::kToFirmware), counters_[0].to_json()},
          {fault_dir_name(FaultDir::kToSil), counters_[1].to_json()}};
}

}  // namespace arcpilot::sil
