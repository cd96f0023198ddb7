#include "arcpilot/tools/image_flash.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <system_error>
#include <vector>

#include "arcpilot/fw/blob.hpp"
#include "arcpilot/fw/crc32.hpp"
#include "arcpilot/tools/aligned_blob.hpp"
#include "arcpilot/tools/elf_image.hpp"
#include "arcpilot/tools/error.hpp"

extern char** environ;

namespace arcpilot::tools {
namespace {

#ifndef ARCPILOT_OBJCOPY
#define ARCPILOT_OBJCOPY "arm-none-eabi-objcopy"
#endif

std::string hex32(std::uint32_t v) {
  char buf[11];
  std::snprintf(buf, sizeof buf, "0x%08x", v);
  return buf;
}

bool write_file(const std::filesystem::path& p, std::span<const std::uint8_t> bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  return static_cast<bool>(out);
}

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::string s{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  const auto nl = s.find('\n');
  return nl == std::string::npos ? s : s.substr(0, nl);
}

// Runs argv without a shell; stderr goes to `err_file`. Returns the exit status or -1.
int run(const std::vector<std::string>& args, const std::filesystem::path& err_file) {
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 2, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Removes the scratch files however the patch ends.
struct Scratch {
  std::filesystem::path data, err, elf;
  ~Scratch() {
    std::error_code ec;
    for (const auto* p : {&data, &err, &elf}) std::filesystem::remove(*p, ec);
  }
};

// The firmware's own reader on a 16-byte aligned copy (it wants an aligned base).
fw::BlobError check_blob(std::span<const std::uint8_t> bytes, fw::BlobInfo& info) {
  return fw::parse_blob(AlignedBlob(bytes).bytes(), info);
}

}  // namespace

void patch_image_section(const std::filesystem::path& in_elf, std::string_view section, std::string_view window_symbol,
                         std::span<const std::uint8_t> bytes, const std::filesystem::path& out_elf) {
  const std::string sec{section};
  const auto image = tools::ElfImage::load(in_elf);
  if (image.section(sec) == nullptr) throw Error(in_elf.string() + ": no " + sec + " section (not an arcpilot image?)");
  const auto window = image.symbol_value(window_symbol);
  if (!window) throw Error(in_elf.string() + ": no " + std::string{window_symbol} + " symbol for the size of " + sec);
  if (bytes.empty()) throw Error("nothing to write into " + sec + " (0 bytes)");
  if (bytes.size() > *window) {
    throw Error(std::to_string(bytes.size()) + " bytes do not fit the " + std::to_string(*window) + "-byte " + sec +
                " window of " + in_elf.string());
  }

  // Scratch files live beside the output so that the final rename stays on one file system.
  const auto dir = out_elf.has_parent_path() ? out_elf.parent_path() : std::filesystem::path{"."};
  std::string stem{"."};
  stem.append(out_elf.filename().string()).append(".").append(std::to_string(::getpid()));
  Scratch scratch{dir / (stem + ".bin"), dir / (stem + ".err"), dir / (stem + ".elf")};
  if (!write_file(scratch.data, bytes)) throw Error("cannot write scratch file " + scratch.data.string());
  std::string update{sec};
  update.append("=").append(scratch.data.string());
  const int rc =
      run({ARCPILOT_OBJCOPY, "--update-section", update, in_elf.string(), scratch.elf.string()}, scratch.err);
  if (rc != 0) {
    const std::string why = read_text(scratch.err);
    throw Error(std::string{ARCPILOT_OBJCOPY} + (rc < 0 ? " could not be run" : " failed") +
                (why.empty() ? std::string{} : ": " + why));
  }

  // Read back what was written: the exact bytes, and the same CRC.
  const auto written = tools::ElfImage::load(scratch.elf);
  const auto* ws = written.section(sec);
  const auto back = written.section_bytes(sec);
  const auto* orig = image.section(sec);
  if (ws == nullptr || ws->addr != orig->addr)
    throw Error("read-back: " + sec + " moved or vanished in the patched image");
  const std::uint32_t want = fw::crc32(bytes), got = fw::crc32(back);
  if (back.size() != bytes.size() || !std::equal(back.begin(), back.end(), bytes.begin()) || want != got) {
    throw Error("read-back of " + sec + " differs: CRC " + hex32(got) + ", expected " + hex32(want));
  }
  std::error_code ec;
  std::filesystem::rename(scratch.elf, out_elf, ec);
  if (ec) throw Error("cannot write " + out_elf.string() + ": " + ec.message());
}

void flash_blob_into_image(const std::filesystem::path& in_elf, std::span<const std::uint8_t> blob,
                           const std::filesystem::path& out_elf) {
  fw::BlobInfo info;
  if (const auto e = check_blob(blob, info); e != fw::BlobError::kOk) {
    throw Error(std::string{"blob rejected, image not written: "} + fw::blob_error_message(e) + " (" +
                fw::blob_error_name(e) + ")");
  }
  // The blob's own CRC-32 must survive the round trip through the image too; the
  // patch already compared the section byte for byte before publishing it.
  patch_image_section(in_elf, ".weights", "__weights_window_size", blob, out_elf);
  const auto written = tools::ElfImage::load(out_elf);
  fw::BlobInfo back;
  if (const auto e = check_blob(written.section_bytes(".weights"), back);
      e != fw::BlobError::kOk || back.crc32 != info.crc32) {
    throw Error("read-back of the flashed blob failed: " + std::string{fw::blob_error_message(e)});
  }
}

}  // namespace arcpilot::tools
