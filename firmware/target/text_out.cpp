#include "text_out.hpp"

#include "arcpilot/hal/mps2/semihost.hpp"

namespace arcpilot::target {

Line& Line::str(const char* s) {
  for (unsigned i = 0; s[i] != '\0' && len_ < kCap && i < kCap; ++i) buf_[len_++] = s[i];
  return *this;
}

Line& Line::dec(std::uint64_t v) {
  char tmp[20];
  unsigned n = 0;
  do {
    tmp[n++] = static_cast<char>('0' + v % 10);
    v /= 10;
  } while (v != 0 && n < sizeof tmp);
  while (n > 0 && len_ < kCap) buf_[len_++] = tmp[--n];
  return *this;
}

Line& Line::hex(std::uint32_t v) {
  static constexpr char kDigits[] = "0123456789abcdef";
  for (int shift = 28; shift >= 0 && len_ < kCap; shift -= 4) buf_[len_++] = kDigits[(v >> shift) & 0xFu];
  return *this;
}

void Line::emit() {
  buf_[len_] = '\n';
  buf_[len_ + 1] = '\0';
  hal::mps2::semihost_write(buf_);
  len_ = 0;
}

}  // namespace arcpilot::target
