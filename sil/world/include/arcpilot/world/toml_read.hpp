// Reading the project's versioned TOML files (scenarios, campaigns): one way to
// name what is wrong, "FILE:LINE: what", for every such format.
#pragma once

#include <toml++/toml.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>

#include "arcpilot/tools/error.hpp"

namespace arcpilot::world::toml_read {

// Thrown by a format's parser, which does not know the file's name;
// parse_text turns it into tools::Error("name:line: what").
struct LineError : tools::Error {
  LineError(std::uint32_t at, const std::string& what) : tools::Error(what), line(at) {}
  std::uint32_t line;
};

inline std::uint32_t line_of(const toml::node& n) { return std::max<std::uint32_t>(1, n.source().begin.line); }

[[noreturn]] inline void fail(const toml::node& at, const std::string& what) { throw LineError(line_of(at), what); }

// Unknown keys are errors (a typo must not silently mean "default").
void check_keys(const toml::table& t, std::initializer_list<std::string_view> allowed, std::string_view where);
const toml::node& require(const toml::table& t, std::string_view key, std::string_view where);
const toml::table& require_table(const toml::table& root, std::string_view key);
// One line of printable text of at most max_bytes.
std::string text_value(const toml::node& n, std::string_view what, std::size_t max_bytes, bool non_empty);
// format = "<format>" and version = <version>.
void check_header(const toml::table& root, std::string_view format, std::int64_t version);

// At most max_bytes of TOML text named `name`, parsed and given to parse(root);
// a syntax error or a LineError becomes tools::Error("name:line: what").
template <typename F>
auto parse_text(std::string_view text, std::string_view name, std::size_t max_bytes, std::string_view kind, F&& parse) {
  const std::string at(name);
  if (text.size() > max_bytes) {
    throw tools::Error(at + ": " + std::to_string(text.size()) + " bytes is larger than a " + std::string(kind) +
                       " may be (at most " + std::to_string(max_bytes) + ")");
  }
  try {
    const toml::table root = toml::parse(text, at);
    return parse(root);
  } catch (const toml::parse_error& e) {
    throw tools::Error(at + ":" + std::to_string(std::max<std::uint32_t>(1, e.source().begin.line)) +
                       ": TOML syntax error: " + std::string(e.description()));
  } catch (const LineError& e) {
    throw tools::Error(at + ":" + std::to_string(e.line) + ": " + e.what());
  }
}

}  // namespace arcpilot::world::toml_read
