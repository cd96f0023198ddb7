#include "arcpilot/fw/policy.hpp"

#include <limits>

namespace arcpilot::fw {

BlobError Policy::load(std::span<const std::uint8_t> flash) {
  BlobInfo info{};
  const BlobError e = parse_blob(flash, info);
  if (e != BlobError::kOk) return e;
  // bind re-checks what the kernels rely on (every tensor in bounds at a
  // 16-byte aligned address) and changes nothing when that fails.
  const bool bound = info.number_type == NumberType::kF32 ? f32_.bind(info, flash) : fixed_.bind(info, flash);
  if (!bound) return BlobError::kTensorMisaligned;
  info_ = info;
  if (info_.number_type == NumberType::kF32) {
    s_f32_ = ::new (static_cast<void*>(scratch_)) nn::Scratch<nn::F32>{};
    s_fixed_ = nullptr;
  } else {
    s_fixed_ = ::new (static_cast<void*>(scratch_)) nn::Scratch<nn::Fixed>{};
    s_f32_ = nullptr;
  }
  loaded_ = true;
  return BlobError::kOk;
}

float Policy::act(const ObsWindow& window) {
  if (!loaded_) return std::numeric_limits<float>::quiet_NaN();
  if (info_.number_type == NumberType::kF32) return f32_.forward(window, *s_f32_);
  return fixed_.forward(window, *s_fixed_);
}

}  // namespace arcpilot::fw
