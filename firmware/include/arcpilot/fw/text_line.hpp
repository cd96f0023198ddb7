// A fixed-size text line built without printf (newlib's pulls in a heap, and
// the firmware has none): the flight loop's log lines and the board's
// semihosting output. An overlong line is cut, never overflows.
#pragma once

#include <cstddef>
#include <cstdint>

#include "arcpilot/fw/arch.hpp"

namespace arcpilot::fw {

class TextLine {
 public:
  TextLine& str(const char* s) {
    while (s != nullptr && *s != '\0' && len_ < arch::kTextLineChars) buf_[len_++] = *s++;
    buf_[len_] = '\0';
    return *this;
  }
  TextLine& dec(std::uint64_t v) {
    char digits[20];
    std::size_t n = 0;
    do {
      digits[n++] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v != 0 && n < sizeof digits);
    while (n > 0 && len_ < arch::kTextLineChars) buf_[len_++] = digits[--n];
    buf_[len_] = '\0';
    return *this;
  }
  TextLine& hex(std::uint32_t v) {  // 8 digits, no prefix
    for (int shift = 28; shift >= 0 && len_ < arch::kTextLineChars; shift -= 4) {
      buf_[len_++] = "0123456789abcdef"[(v >> shift) & 0xFu];
    }
    buf_[len_] = '\0';
    return *this;
  }
  const char* c_str() const { return buf_; }
  std::size_t size() const { return len_; }
  // The line with '\n' appended (there is always room for it), for a terminal.
  const char* terminated() {
    buf_[len_] = '\n';
    buf_[len_ + 1] = '\0';
    return buf_;
  }

 private:
  char buf_[arch::kTextLineChars + 2] = {};  // the text, '\n' and NUL
  std::size_t len_ = 0;
};

}  // namespace arcpilot::fw
