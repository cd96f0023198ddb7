#include "arcpilot/tools/files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "arcpilot/tools/error.hpp"

namespace arcpilot::tools {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const fs::path& p, const std::string& what) { throw Error(p.string() + ": " + what); }

// A hidden sibling of `dest`, unique in this process, that ends like `dest`.
fs::path temp_sibling(const fs::path& dest) {
  static std::atomic<unsigned> counter{0};
  const std::string name =
      ".partial-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + "-" + dest.filename().string();
  return dest.parent_path() / name;
}

std::string with_article(std::string_view kind) {
  const bool vowel = !kind.empty() && std::string_view("aeiouAEIOU").find(kind.front()) != std::string_view::npos;
  return (vowel ? "an " : "a ") + std::string(kind);
}

int open_input(const fs::path& path, std::string_view kind) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail(path, "cannot open " + std::string(kind) + ": " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISDIR(st.st_mode)) {
    ::close(fd);
    fail(path, "is a directory, not " + with_article(kind));
  }
  return fd;
}

}  // namespace

std::vector<std::uint8_t> read_input_file(const fs::path& path, std::string_view kind, std::size_t max_bytes) {
  const int fd = open_input(path, kind);
  std::vector<std::uint8_t> bytes;
  std::uint8_t buf[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int err = errno;
      ::close(fd);
      fail(path, "cannot read " + std::string(kind) + ": " + std::strerror(err));
    }
    if (n == 0) break;
    if (bytes.size() + static_cast<std::size_t>(n) > max_bytes) {
      ::close(fd);
      fail(path, "more than " + std::to_string(max_bytes) + " bytes, too large for " + with_article(kind));
    }
    bytes.insert(bytes.end(), buf, buf + n);
  }
  ::close(fd);
  return bytes;
}

std::string read_input_text(const fs::path& path, std::string_view kind, std::size_t max_bytes) {
  const auto bytes = read_input_file(path, kind, max_bytes);
  return {bytes.begin(), bytes.end()};
}

void check_input_file(const fs::path& path, std::string_view kind) { ::close(open_input(path, kind)); }

StagedFile::StagedFile(fs::path dest) : dest_(std::move(dest)), temp_(temp_sibling(dest_)) {}

StagedFile::StagedFile(StagedFile&& o) noexcept : dest_(std::move(o.dest_)), temp_(std::move(o.temp_)), done_(o.done_) {
  o.dest_.clear();
  o.temp_.clear();
  o.done_ = true;
}

StagedFile& StagedFile::operator=(StagedFile&& o) noexcept {
  if (this != &o) {
    discard();
    dest_ = std::move(o.dest_);
    temp_ = std::move(o.temp_);
    done_ = o.done_;
    o.dest_.clear();
    o.temp_.clear();
    o.done_ = true;
  }
  return *this;
}

void StagedFile::commit() {
  if (done_ || dest_.empty()) return;
  std::error_code ec;
  fs::rename(temp_, dest_, ec);
  if (ec) fail(dest_, "cannot write: " + ec.message());
  done_ = true;
}

void StagedFile::discard() noexcept {
  if (done_ || temp_.empty()) return;
  std::error_code ec;
  fs::remove(temp_, ec);
  done_ = true;
}

void write_file_atomically(const fs::path& path, std::span<const std::uint8_t> bytes) {
  check_output_file(path);
  StagedFile out(path);
  {
    std::ofstream f(out.temp_path(), std::ios::binary | std::ios::trunc);
    if (!f) fail(path, std::string("cannot create: ") + std::strerror(errno));
    f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    f.close();
    if (!f) fail(path, std::string("cannot write: ") + std::strerror(errno));
  }
  out.commit();
}

void write_file_atomically(const fs::path& path, std::string_view text) {
  write_file_atomically(path,
                        std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
}

void check_output_file(const fs::path& path) {
  std::error_code ec;
  if (path.empty()) throw Error("an output file name is empty");
  if (fs::is_directory(path, ec)) fail(path, "is a directory, not a file to write");
  const fs::path parent = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  if (!fs::is_directory(parent, ec)) fail(path, "cannot write: folder " + parent.string() + " does not exist");
}

OutputDir::OutputDir(fs::path dir) : dir_(std::move(dir)) {
  std::error_code ec;
  if (dir_.empty()) throw Error("the output folder name is empty");
  if (fs::exists(dir_, ec)) {
    if (!fs::is_directory(dir_, ec)) fail(dir_, "exists and is not a folder");
  } else {
    for (fs::path p = dir_; !p.empty() && !fs::exists(p, ec); p = p.parent_path()) {
      created_.insert(created_.begin(), p);
      if (p == p.parent_path()) break;
    }
    fs::create_directories(dir_, ec);
    if (ec) {
      const std::string why = ec.message();
      for (auto it = created_.rbegin(); it != created_.rend(); ++it) fs::remove(*it, ec);
      fail(dir_, "cannot create the output folder: " + why);
    }
  }
  // A folder can exist and still refuse files (permissions, read-only mount).
  StagedFile probe(dir_ / "probe");
  {
    std::ofstream f(probe.temp_path());
    if (!f) {
      const std::string why = std::strerror(errno);
      probe.discard();
      for (auto it = created_.rbegin(); it != created_.rend(); ++it) fs::remove(*it, ec);
      fail(dir_, "cannot write into the output folder: " + why);
    }
  }
}

OutputDir::~OutputDir() {
  if (keep_) return;
  std::error_code ec;
  for (auto it = created_.rbegin(); it != created_.rend(); ++it) fs::remove(*it, ec);  // only if empty
}

}  // namespace arcpilot::tools
