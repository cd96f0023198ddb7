#include "selftest.hpp"

#include <bit>

#include "arcpilot/fw/byte_order.hpp"
#include "arcpilot/fw/controller.hpp"
#include "arcpilot/fw/crc32.hpp"
#include "arcpilot/hal/mps2/stack_paint.hpp"
#include "arcpilot/hal/mps2/systick.hpp"
#include "arcpilot/target/golden_format.hpp"
#include "text_out.hpp"

namespace arcpilot::target {
namespace {

using fw::get_u16;
using fw::get_u32;
float f32(std::span<const std::uint8_t> b, std::size_t off) { return std::bit_cast<float>(get_u32(b, off)); }

int bad_golden(const char* why) {
  emit(fw::TextLine{}.str("GOLDEN bad: ").str(why));
  return golden::kExitBadGolden;
}

fw::SensorSet sensor_set(std::span<const std::uint8_t> rec) {
  fw::SensorSet s;
  s.tick = get_u32(rec, golden::kRecOffTick);
  s.psi_rad = f32(rec, golden::kRecOffFloats + 0);
  s.speed_mps = f32(rec, golden::kRecOffFloats + 4);
  s.chi_rad = f32(rec, golden::kRecOffFloats + 8);
  s.d0_m = f32(rec, golden::kRecOffFloats + 12);
  for (std::size_t i = 0; i < arch::kRays; ++i) s.ranges_m[i] = f32(rec, golden::kRecOffFloats + 16 + 4 * i);
  return s;
}

}  // namespace

int run_selftest(fw::Controller& controller, std::span<const std::uint8_t> golden) {
  using namespace golden;
  if (golden.size() < kHeaderSize || get_u32(golden, kOffMagic) != kMagic) return kExitNoGolden;
  if (get_u16(golden, kOffVersion) != kVersion) return bad_golden("version");
  if (get_u16(golden, kOffHeaderSize) != kHeaderSize) return bad_golden("header size");
  if (get_u32(golden, kOffRecordSize) != kRecordSize) return bad_golden("record size");
  const std::uint32_t count = get_u32(golden, kOffCount);
  if (count > kMaxRecords || kHeaderSize + std::size_t{count} * kRecordSize > golden.size())
    return bad_golden("record count");
  const auto records = golden.subspan(kHeaderSize, std::size_t{count} * kRecordSize);
  if (fw::crc32(records) != get_u32(golden, kOffCrc)) return bad_golden("crc");

  emit(fw::TextLine{}.str("SELFTEST records=").dec(count));
  std::uint64_t total_cycles = 0, max_cycles = 0, steps = 0;
  for (std::uint32_t i = 0; i < count; ++i) {
    const auto rec = records.subspan(std::size_t{i} * kRecordSize, kRecordSize);
    const std::uint32_t kind = get_u32(rec, kRecOffKind);
    const std::uint32_t tick = get_u32(rec, kRecOffTick);
    if (kind == static_cast<std::uint32_t>(Kind::kRearm)) {
      controller.reset_episode();
      emit(fw::TextLine{}.str("R ").dec(tick));
      continue;
    }
    if (kind != static_cast<std::uint32_t>(Kind::kFresh) && kind != static_cast<std::uint32_t>(Kind::kStale))
      return bad_golden("record kind");
    const fw::SensorSet set = sensor_set(rec);
    const std::uint64_t t0 = hal::mps2::systick_cycles();
    const fw::Command cmd =
        kind == static_cast<std::uint32_t>(Kind::kFresh) ? controller.step(set) : controller.step_stale(tick);
    const std::uint64_t dt = hal::mps2::systick_cycles() - t0;
    total_cycles += dt;
    max_cycles = dt > max_cycles ? dt : max_cycles;
    ++steps;
    const auto& st = controller.status();
    emit(fw::TextLine{}
             .str("T ")
             .dec(cmd.tick)
             .str(" ")
             .hex(std::bit_cast<std::uint32_t>(st.last_action))
             .str(" ")
             .hex(std::bit_cast<std::uint32_t>(cmd.a_lat_mps2))
             .str(" ")
             .dec(static_cast<std::uint32_t>(cmd.mode))
             .str(" ")
             .hex(st.faults));
  }
  // Core cycles at hal::mps2::kCoreClockHz; the host converts (docs/TARGET.md).
  emit(fw::TextLine{}.str("CYCLES steps=").dec(steps).str(" total=").dec(total_cycles).str(" max=").dec(max_cycles));
  emit(fw::TextLine{}
           .str("STACK used=")
           .dec(hal::mps2::stack_used_bytes())
           .str(" size=")
           .dec(hal::mps2::stack_size_bytes()));
  return controller.status().blob_error == fw::BlobError::kOk ? kExitOk : kExitBlobRejected;
}

}  // namespace arcpilot::target
