// The test helpers themselves.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using arcpilot::test::TempDir;

TEST(TempDir, AFolderThatCannotBeMadeIsAnErrorNotAnEmptyPath) {
  try {
    TempDir t("x", "/nonexistent/base");
    FAIL() << "made " << t.path();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("mkdtemp(/nonexistent/base/x-XXXXXX) failed"), std::string::npos) << e.what();
  }
}

TEST(TempDir, RemovesItsTreeButNothingALinkPointsTo) {
  const TempDir outside("arcpilot-tempdir-outside");
  std::ofstream(outside / "keep.txt") << "keep\n";
  fs::path made;
  {
    const TempDir t("arcpilot-tempdir");
    made = t.path();
    EXPECT_TRUE(fs::is_directory(made));
    EXPECT_NE(made.filename().string().rfind("arcpilot-tempdir-", 0), std::string::npos);
    fs::create_directories(t / "a" / "b");
    std::ofstream(t / "a" / "b" / "f.txt") << "x\n";
    fs::create_directory_symlink(outside.path(), t / "link");
    EXPECT_EQ(t.file("f"), (made / "f").string());
  }
  EXPECT_FALSE(fs::exists(made));
  EXPECT_TRUE(fs::exists(outside / "keep.txt"));
}

TEST(TempDir, TwoAreNeverTheSame) {
  const TempDir a("arcpilot-tempdir"), b("arcpilot-tempdir");
  EXPECT_NE(a.path(), b.path());
}

}  // namespace
