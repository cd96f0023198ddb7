// The names of an enum's values on command lines, in JSON and in logs: one
// table per enum, so that parsing and printing cannot disagree. Lookups are
// linear over the table (N is a handful).
#pragma once

#include <cstddef>
#include <string_view>

namespace arcpilot::fw {

template <class E>
struct Named {
  E value;
  const char* name;
};

template <class E, std::size_t N>
constexpr const char* name_of(const Named<E> (&table)[N], E v) {
  for (const Named<E>& n : table)
    if (n.value == v) return n.name;
  return "?";
}

// False (and `out` untouched) when `name` is not in the table.
template <class E, std::size_t N>
constexpr bool parse_named(const Named<E> (&table)[N], std::string_view name, E& out) {
  for (const Named<E>& n : table) {
    if (name == n.name) {
      out = n.value;
      return true;
    }
  }
  return false;
}

}  // namespace arcpilot::fw
