#include "arcpilot/world/toml_read.hpp"

#include <cstdio>

namespace arcpilot::world::toml_read {

void check_keys(const toml::table& t, std::initializer_list<std::string_view> allowed, std::string_view where) {
  for (auto&& [key, node] : t) {
    if (std::find(allowed.begin(), allowed.end(), key.str()) == allowed.end()) {
      const std::uint32_t line = key.source().begin.line ? key.source().begin.line : line_of(node);
      throw LineError(line, "unknown key '" + std::string(key.str()) + "' in " + std::string(where));
    }
  }
}

const toml::node& require(const toml::table& t, std::string_view key, std::string_view where) {
  const toml::node* n = t.get(key);
  if (!n) fail(t, "missing key '" + std::string(key) + "' in " + std::string(where));
  return *n;
}

const toml::table& require_table(const toml::table& root, std::string_view key) {
  const toml::node* n = root.get(key);
  if (!n) fail(root, "missing table [" + std::string(key) + "]");
  if (!n->is_table()) fail(*n, "'" + std::string(key) + "' must be a table ([" + std::string(key) + "])");
  return *n->as_table();
}

std::string text_value(const toml::node& n, std::string_view what, std::size_t max_bytes, bool non_empty) {
  if (!n.is_string() || (non_empty && n.as_string()->get().empty())) {
    fail(n, std::string(what) + (non_empty ? " must be a non-empty string" : " must be a string"));
  }
  const std::string& s = n.as_string()->get();
  if (s.size() > max_bytes) {
    fail(n, std::string(what) + " is " + std::to_string(s.size()) + " bytes long (at most " +
                std::to_string(max_bytes) + ")");
  }
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    // C0, DEL, and C1 (U+0080..U+009F, UTF-8 C2 80..C2 9F): the toml++ parser has
    // already checked that the text is valid UTF-8.
    const bool c1 = c == 0xC2 && i + 1 < s.size() && static_cast<unsigned char>(s[i + 1]) <= 0x9F;
    if (c < 0x20 || c == 0x7F || c1) {
      char code[8];
      std::snprintf(code, sizeof code, "U+%04X", c1 ? static_cast<unsigned>(static_cast<unsigned char>(s[i + 1])) : c);
      fail(n, std::string(what) + " must not contain control characters (" + code + " at byte " +
                  std::to_string(i + 1) + ")");
    }
  }
  return s;
}

void check_header(const toml::table& root, std::string_view format, std::int64_t version) {
  const toml::node& f = require(root, "format", "the file");
  if (f.value<std::string_view>() != format) fail(f, "format must be \"" + std::string(format) + "\"");
  const toml::node& v = require(root, "version", "the file");
  if (!v.is_integer()) fail(v, "version must be an integer");
  const std::int64_t got = v.as_integer()->get();
  if (got != version) {
    fail(v,
         "unsupported version " + std::to_string(got) + " (this build reads version " + std::to_string(version) + ")");
  }
}

}  // namespace arcpilot::world::toml_read
