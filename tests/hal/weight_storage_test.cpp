// The emulated flash file.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "arcpilot/hal/linux/platform.hpp"
#include "support/temp_dir.hpp"

namespace host = arcpilot::hal::host;

namespace {

// One scratch folder for the file's tests, removed when the test program ends.
const arcpilot::test::TempDir& scratch() {
  static const arcpilot::test::TempDir dir("arcpilot-flash");
  return dir;
}

std::string write_file(const std::string& name, std::size_t size) {
  const std::string path = scratch().file(name);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  for (std::size_t i = 0; i < size; ++i) std::fputc(static_cast<int>((i * 7 + 3) & 0xFF), f);
  std::fclose(f);
  return path;
}

}  // namespace

TEST(HalWeightStorage, LoadsTheWholeFileAligned) {
  auto storage = std::make_unique<host::FileWeightStorage>();
  std::string error;
  const std::string path = write_file("small", 1000);
  ASSERT_TRUE(storage->load(path, error)) << error;
  const auto w = storage->weights();
  ASSERT_EQ(w.size(), 1000u);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(w.data()) % 16, 0u);
  for (std::size_t i = 0; i < w.size(); ++i) ASSERT_EQ(w[i], static_cast<std::uint8_t>((i * 7 + 3) & 0xFF));
  std::remove(path.c_str());
}

TEST(HalWeightStorage, ExactlyThePartitionFitsOneByteMoreDoesNot) {
  auto storage = std::make_unique<host::FileWeightStorage>();
  std::string error;
  const std::string fits = write_file("fits", host::kFlashPartitionBytes);
  ASSERT_TRUE(storage->load(fits, error)) << error;
  EXPECT_EQ(storage->weights().size(), host::kFlashPartitionBytes);
  const std::string big = write_file("big", host::kFlashPartitionBytes + 1);
  EXPECT_FALSE(storage->load(big, error));
  EXPECT_NE(error.find("larger than the 262144-byte flash partition"), std::string::npos) << error;
  EXPECT_TRUE(storage->weights().empty());  // nothing half-loaded
  std::remove(fits.c_str());
  std::remove(big.c_str());
}

TEST(HalWeightStorage, MissingFileAndEmptyFile) {
  auto storage = std::make_unique<host::FileWeightStorage>();
  std::string error;
  EXPECT_FALSE(storage->load("/nonexistent/arcpilot.blob", error));
  EXPECT_NE(error.find("cannot open flash file '/nonexistent/arcpilot.blob'"), std::string::npos) << error;
  const std::string empty = write_file("empty", 0);
  ASSERT_TRUE(storage->load(empty, error)) << error;
  EXPECT_TRUE(storage->weights().empty());
  std::remove(empty.c_str());
}

// A folder given as the flash file says so, with its path.
TEST(HalWeightStorage, DirectoryIsNotAFlashFile) {
  auto storage = std::make_unique<host::FileWeightStorage>();
  std::string error;
  EXPECT_FALSE(storage->load(scratch().path().string(), error));
  EXPECT_EQ(error, scratch().path().string() + ": is a directory, not a flash file");
  EXPECT_TRUE(storage->weights().empty());
}

TEST(HalClock, MonotonicMicroseconds) {
  host::MonotonicClock clock;
  const std::uint64_t a = clock.now_us();
  const std::uint64_t b = clock.now_us();
  EXPECT_GE(b, a);
  EXPECT_GT(a, 0u);
}
