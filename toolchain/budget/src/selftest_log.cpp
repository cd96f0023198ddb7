#include "arcpilot/target/selftest_log.hpp"

#include <charconv>
#include <sstream>

#include "arcpilot/tools/error.hpp"

namespace arcpilot::target {
namespace {

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> parts;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && line[i] == ' ') ++i;
    const std::size_t j = line.find(' ', i);
    const std::size_t end = j == std::string_view::npos ? line.size() : j;
    if (end > i) parts.push_back(line.substr(i, end - i));
    i = end;
  }
  return parts;
}

template <typename T>
bool num(std::string_view s, T& v, int base = 10) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v, base);
  return r.ec == std::errc{} && r.ptr == s.data() + s.size();
}

// "key=value" with the expected key.
template <typename T>
bool keyed(std::string_view s, std::string_view key, T& v) {
  if (s.size() <= key.size() + 1 || s.substr(0, key.size()) != key || s[key.size()] != '=') return false;
  return num(s.substr(key.size() + 1), v);
}

}  // namespace

SelftestLog parse_selftest_log(std::string_view text) {
  SelftestLog out;
  std::size_t line_no = 0;
  while (!text.empty()) {
    const std::size_t nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    text = nl == std::string_view::npos ? std::string_view{} : text.substr(nl + 1);
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const auto p = split(line);
    if (p.empty()) continue;
    const auto bad = [&] {
      throw tools::Error("self-test output line " + std::to_string(line_no) + " malformed: " + std::string{line});
    };
    if (p[0] == "ARCPILOT") {
      out.banner = std::string{line};
    } else if (p[0] == "BOOT") {
      if (p.size() != 4 || p[1].substr(0, 5) != "blob=" || p[2].substr(0, 4) != "crc=" ||
          p[3].substr(0, 6) != "state=" || !num(p[2].substr(4), out.boot_crc, 16))
        bad();
      out.boot_blob = std::string{p[1].substr(5)};
      out.boot_state = std::string{p[3].substr(6)};
    } else if (p[0] == "SELFTEST") {
      std::uint32_t n = 0;
      if (p.size() != 2 || !keyed(p[1], "records", n)) bad();
      out.records = n;
    } else if (p[0] == "T") {
      TickLine t;
      if (p.size() != 6 || !num(p[1], t.tick) || !num(p[2], t.a_n_bits, 16) || !num(p[3], t.a_lat_bits, 16) ||
          !num(p[4], t.mode) || !num(p[5], t.faults, 16))
        bad();
      out.ticks.push_back(t);
    } else if (p[0] == "R") {
      std::uint32_t tick = 0;
      if (p.size() != 2 || !num(p[1], tick)) bad();
      out.rearms.push_back(tick);
    } else if (p[0] == "CYCLES") {
      std::uint64_t s = 0, t = 0, m = 0;
      if (p.size() != 4 || !keyed(p[1], "steps", s) || !keyed(p[2], "total", t) || !keyed(p[3], "max", m)) bad();
      out.steps = s;
      out.total_cycles = t;
      out.max_cycles = m;
    } else if (p[0] == "STACK") {
      std::uint64_t u = 0, s = 0;
      if (p.size() != 3 || !keyed(p[1], "used", u) || !keyed(p[2], "size", s)) bad();
      out.stack_used = u;
      out.stack_size = s;
    } else {
      out.other.emplace_back(line);
    }
  }
  if (out.banner.empty()) throw tools::Error("self-test output has no ARCPILOT banner (did the image boot?)");
  return out;
}

}  // namespace arcpilot::target
