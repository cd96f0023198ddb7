// Formatting for semihosting lines without printf (newlib's pulls in a heap).
#pragma once

#include <cstdint>

namespace arcpilot::target {

// Appends into a fixed line buffer; overlong lines are cut, never overflow.
class Line {
 public:
  Line& str(const char* s);
  Line& dec(std::uint64_t v);
  Line& hex(std::uint32_t v);  // 8 digits, no prefix
  void emit();                 // adds '\n', writes, clears

 private:
  static constexpr unsigned kCap = 120;
  char buf_[kCap + 2] = {};
  unsigned len_ = 0;
};

}  // namespace arcpilot::target
