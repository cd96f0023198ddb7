// The weight-blob reader on arbitrary bytes. An input starting with 0x00 or
// 0x01 is that byte and a blob, whose CRC is fixed up first on 0x01 so that
// mutations reach the checks behind it; any other input (a shipped blob, say)
// is the blob itself. A blob that
// passes loads into a Controller, which must then only ever command finite
// values inside the airframe limit.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "arcpilot/fw/blob.hpp"
#include "arcpilot/fw/controller.hpp"
#include "arcpilot/fw/crc32.hpp"
#include "fuzz_check.hpp"

namespace fw = arcpilot::fw;
namespace blob = arcpilot::fw::blob;

namespace {

constexpr std::size_t kMaxBlob = 256 * 1024;  // the flash partition
alignas(64) std::uint8_t g_flash[kMaxBlob];

void fix_crc(std::uint8_t* b, std::size_t n) {
  if (n < blob::kOffCrc + 4) return;
  std::uint32_t total = 0;
  std::memcpy(&total, b + blob::kOffTotalSize, 4);
  const std::size_t end = std::min<std::size_t>(total, n);
  if (end < blob::kOffCrc + 4) return;
  fw::Crc32 crc;
  crc.update({b, blob::kOffCrc});
  crc.update({b + blob::kOffCrc + 4, end - blob::kOffCrc - 4});
  const std::uint32_t v = crc.value();
  std::memcpy(b + blob::kOffCrc, &v, 4);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const bool prefixed = size >= 1 && data[0] <= 1;
  const bool fix = prefixed && data[0] == 1;
  const std::size_t skip = prefixed ? 1 : 0;
  const std::size_t n = size - skip;
  if (n > kMaxBlob) return 0;
  if (n > 0) std::memcpy(g_flash, data + skip, n);
  if (fix) fix_crc(g_flash, n);
  const std::span<const std::uint8_t> bytes(g_flash, n);

  fw::BlobInfo info;
  const fw::BlobError e = fw::parse_blob(bytes, info);
  FUZZ_CHECK(e < fw::BlobError::kCount);
  FUZZ_CHECK(fw::blob_error_message(e) != nullptr);
  if (e != fw::BlobError::kOk) return 0;
  FUZZ_CHECK(info.total_size <= n);

  static fw::Controller ctrl;  // 3 KiB: static, as on the board
  FUZZ_CHECK(ctrl.init(bytes) == fw::BlobError::kOk);
  FUZZ_CHECK(ctrl.status().state == fw::FwState::kStandby);
  const float limit = ctrl.params().lat_acc_limit_mps2;
  fw::SensorSet s;
  s.speed_mps = ctrl.params().speed_mps;
  for (std::uint32_t t = 0; t < 2 * arcpilot::arch::kWindow; ++t) {
    s.tick = t;
    s.psi_rad = -3.0f + 0.6f * static_cast<float>(t);
    s.chi_rad = 1.0f - 0.2f * static_cast<float>(t);
    s.d0_m = 300.0f - 7.0f * static_cast<float>(t);
    for (std::size_t i = 0; i < s.ranges_m.size(); ++i) s.ranges_m[i] = 5.0f + 5.0f * static_cast<float>((t + i) % 10);
    const fw::Command c = ctrl.step(s);
    FUZZ_CHECK(std::isfinite(c.a_lat_mps2));
    FUZZ_CHECK(std::fabs(c.a_lat_mps2) <= limit);
    FUZZ_CHECK(c.mode == fw::FwState::kActive || c.mode == fw::FwState::kFailsafe);
  }
  return 0;
}
