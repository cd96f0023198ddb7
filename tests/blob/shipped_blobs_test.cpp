// Every weight blob shipped in firmware/weights loads as the firmware loads it and
// is the one its provenance file describes (algorithm, number type, seed,
// episodes, the trainer's tag).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "arcpilot/fw/blob.hpp"
#include "arcpilot/tools/aligned_blob.hpp"
#include "arcpilot/tools/blob_tools.hpp"

namespace {

namespace fs = std::filesystem;
using namespace arcpilot;

TEST(ShippedBlobs, EachLoadsAndMatchesItsProvenance) {
  int blobs = 0;
  for (const auto& entry : fs::directory_iterator(ARCPILOT_WEIGHTS_DIR)) {
    if (entry.path().extension() != ".bin") continue;
    ++blobs;
    const fs::path bin = entry.path();
    const fs::path prov = fs::path(bin).replace_extension(".provenance.json");
    SCOPED_TRACE(bin.filename().string());
    ASSERT_TRUE(fs::exists(prov)) << prov << " is missing";
    const nlohmann::json j = nlohmann::json::parse(std::ifstream(prov));
    EXPECT_EQ(j.at("blob").get<std::string>(), "firmware/weights/" + bin.filename().string());

    const auto bytes = tools::read_blob_file(bin.string());
    fw::BlobInfo info;
    ASSERT_EQ(fw::parse_blob(tools::AlignedBlob(bytes).bytes(), info), fw::BlobError::kOk);
    EXPECT_EQ(j.at("algorithm").get<std::string>(), arch::algorithm_name(info.algorithm));
    EXPECT_EQ(j.at("number_type").get<std::string>(), info.number_type == fw::NumberType::kF32 ? "f32" : "fixed");
    EXPECT_EQ(j.at("seed").get<std::uint64_t>(), info.seed);
    EXPECT_EQ(j.at("episodes").get<std::uint32_t>(), info.episodes);
    const std::string tag(reinterpret_cast<const char*>(info.tag.data()),
                          strnlen(reinterpret_cast<const char*>(info.tag.data()), info.tag.size()));
    EXPECT_EQ(
        tag.rfind("arcpilot-train " + j.at("algorithm").get<std::string>() + " " + j.at("preset").get<std::string>(),
                  0),
        0u)
        << tag;
  }
  EXPECT_GE(blobs, 3);
}

}  // namespace
