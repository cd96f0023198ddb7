// Integer command-line flags, checked as text before CLI11 converts them.
// CLI11 2.1 alone reads "-5" into an unsigned as 2^64 - 5, "18446744073709551616"
// as 2^64 - 1 and "010" as octal 8, and prints a range's double bound with 309
// digits. A flag given to `integer_in` takes plain decimal digits (a leading '-'
// only where the range is negative), within [lo, hi]; anything else is refused
// with the flag's name and the range:
//   --seed: must be an integer in 0..18446744073709551615, got '-5'
// Use it with transform(): the accepted text is rewritten without leading zeros,
// so CLI11's own conversion (base 0: "010" is octal) reads the same number.
#pragma once

#include <CLI/CLI.hpp>

#include <charconv>
#include <limits>
#include <string>
#include <type_traits>

namespace arcpilot::tools {

template <typename T>
std::string integer_range_text(T lo, T hi) {
  return std::to_string(lo) + ".." + std::to_string(hi);
}

template <typename T>
CLI::Validator integer_in(T lo = std::numeric_limits<T>::min(), T hi = std::numeric_limits<T>::max()) {
  static_assert(std::is_integral_v<T> && !std::is_same_v<T, bool>);
  const std::string range = integer_range_text(lo, hi);
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        std::string why = "must be an integer in " + range + ", got '" + text + "'";
        const bool negative = !text.empty() && text.front() == '-';
        const std::size_t first = negative ? 1 : 0;
        if (text.size() == first) return why;
        for (std::size_t i = first; i < text.size(); ++i) {
          if (text[i] < '0' || text[i] > '9') return why;
        }
        if (negative && lo >= 0) return why;
        // Magnitude in the widest type of the same signedness; out of it is out of range.
        using Wide = std::conditional_t<std::is_signed_v<T>, long long, unsigned long long>;
        Wide v{};
        const char* b = text.data();
        const char* e = text.data() + text.size();
        const auto [end, ec] = std::from_chars(b, e, v, 10);
        if (ec != std::errc{} || end != e) return why;
        if (v < static_cast<Wide>(lo) || v > static_cast<Wide>(hi)) return why;
        text = std::to_string(v);
        return {};
      },
      "INT in " + range);
}

}  // namespace arcpilot::tools
