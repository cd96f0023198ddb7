// A scratch folder for one test: a fresh mkdtemp folder under the system's temp
// directory, removed with everything in it (std::filesystem, never a shell) when
// the test ends. Creating it either succeeds or throws, which gtest reports as a
// failure of the test: there is no empty or half-made path to remove later.
#pragma once

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>

#include <stdlib.h>

namespace arcpilot::test {

class TempDir {
 public:
  explicit TempDir(std::string_view prefix = "arcpilot-test") : TempDir(prefix, system_temp()) {}
  // In `base` instead (a test that needs /tmp itself, whatever TMPDIR says).
  TempDir(std::string_view prefix, const std::filesystem::path& base) {
    const std::string pattern = (base / (std::string(prefix) + "-XXXXXX")).string();
    std::string tmpl = pattern;
    if (::mkdtemp(tmpl.data()) == nullptr) {
      throw std::runtime_error("TempDir: mkdtemp(" + pattern + ") failed: " + std::strerror(errno));
    }
    path_ = tmpl;
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);  // symlinks inside are removed, not followed
  }

  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(std::string_view name) const { return path_ / name; }
  // A file in the folder, as a string (for C APIs and command lines).
  std::string file(std::string_view name) const { return (path_ / name).string(); }

 private:
  static std::filesystem::path system_temp() {
    std::error_code ec;
    std::filesystem::path base = std::filesystem::temp_directory_path(ec);
    if (ec) throw std::runtime_error("TempDir: no temp directory: " + ec.message());
    return base;
  }

  std::filesystem::path path_;
};

}  // namespace arcpilot::test
