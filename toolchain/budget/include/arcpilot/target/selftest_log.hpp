// Parsing what the image prints over semihosting (docs/TARGET.md, "Self-test
// protocol"). Unknown lines are kept aside, malformed known lines are errors.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace arcpilot::target {

struct TickLine {
  std::uint32_t tick = 0;
  std::uint32_t a_n_bits = 0;    // IEEE-754 bits of Status::last_action
  std::uint32_t a_lat_bits = 0;  // bits of Command::a_lat_mps2
  std::uint32_t mode = 0;        // FwState
  std::uint32_t faults = 0;      // Status::faults
};

struct SelftestLog {
  std::string banner;     // "ARCPILOT <version> mps2-an386"
  std::string boot_blob;  // blob_error_name, e.g. "ok", "bad_crc"
  std::uint32_t boot_crc = 0;
  std::string boot_state;                // state_name after init
  std::optional<std::uint32_t> records;  // SELFTEST records=
  std::vector<TickLine> ticks;           // one per step / step_stale, in order
  std::vector<std::uint32_t> rearms;     // ticks of the R lines
  std::optional<std::uint64_t> steps, total_cycles, max_cycles;
  std::optional<std::uint64_t> stack_used, stack_size;
  std::vector<std::string> other;  // log lines, GOLDEN/FAULT lines
};

// Throws tools::Error naming the malformed line.
SelftestLog parse_selftest_log(std::string_view text);

}  // namespace arcpilot::target
