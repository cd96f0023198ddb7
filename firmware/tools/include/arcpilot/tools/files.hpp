// Input and output files of the host commands (eval, sil, train, blob, scenario,
// budget), one policy for all (docs/SIL.md, "Outputs and failures"):
// - an input is read whole, and what is wrong with it names the path and what it
//   should have been: "PATH: is a directory, not a weight blob";
// - an output is written under a temporary name in its destination folder and
//   renamed into place when complete; one that is never committed is removed.
// Errors are tools::Error (arcpilot/tools/error.hpp): "PATH: what".
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace arcpilot::tools {

// The whole file, at most `max_bytes` (a FIFO or a device need not end). `kind`
// names what the file should be ("weight blob", "ELF image"):
//   PATH: cannot open weight blob: No such file or directory
//   PATH: is a directory, not a weight blob
//   PATH: more than 1048576 bytes, too large for a weight blob
std::vector<std::uint8_t> read_input_file(const std::filesystem::path& path, std::string_view kind,
                                          std::size_t max_bytes);
std::string read_input_text(const std::filesystem::path& path, std::string_view kind, std::size_t max_bytes);
// For an input another program reads (an ELF image for objcopy): it exists, is
// not a directory and can be opened for reading.
void check_input_file(const std::filesystem::path& path, std::string_view kind);

// One output file. The owner writes temp_path() (a hidden sibling of path() that
// keeps its extension, so tools that go by the extension still work); commit()
// renames it over path(); destroyed uncommitted, the temporary file is removed.
class StagedFile {
 public:
  StagedFile() = default;
  explicit StagedFile(std::filesystem::path dest);
  StagedFile(StagedFile&& o) noexcept;
  StagedFile& operator=(StagedFile&& o) noexcept;
  StagedFile(const StagedFile&) = delete;
  StagedFile& operator=(const StagedFile&) = delete;
  ~StagedFile() { discard(); }

  const std::filesystem::path& path() const { return dest_; }
  const std::filesystem::path& temp_path() const { return temp_; }
  bool empty() const { return dest_.empty(); }
  // Throws when the temporary file is missing or cannot be renamed.
  void commit();
  // Removes the temporary file (if any); the destination is untouched.
  void discard() noexcept;

 private:
  std::filesystem::path dest_, temp_;
  bool done_ = false;
};

// A whole file at once through a StagedFile: complete, or not written at all.
void write_file_atomically(const std::filesystem::path& path, std::span<const std::uint8_t> bytes);
void write_file_atomically(const std::filesystem::path& path, std::string_view text);

// An output folder: created (with its parents) if needed, and checked to accept
// files. Destroyed before keep(), it removes the folders it created if they are
// still empty, so a command that fails early leaves no empty folder behind.
class OutputDir {
 public:
  explicit OutputDir(std::filesystem::path dir);
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;
  ~OutputDir();
  const std::filesystem::path& path() const { return dir_; }
  std::filesystem::path operator/(std::string_view name) const { return dir_ / name; }
  void keep() { keep_ = true; }

 private:
  std::filesystem::path dir_;
  std::vector<std::filesystem::path> created_;  // outermost first
  bool keep_ = false;
};

// For an output file's destination: its folder exists, and it is not a folder itself.
void check_output_file(const std::filesystem::path& path);

}  // namespace arcpilot::tools
