// The one architecture header: every compile-time size in the firmware and the
// SPEC's physical defaults that the firmware needs. Nothing else defines them.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "arcpilot/fw/named.hpp"

namespace arcpilot::arch {

// Sensors and observation (SPEC §1, §2).
inline constexpr std::size_t kRays = 9;
inline constexpr std::size_t kObsDim = 3 + kRays;  // [psi, chi, d0, d1..d9]
inline constexpr std::size_t kWindow = 5;          // T: history length

// Networks (SPEC §3).
inline constexpr std::size_t kLstmUnits = 20;
inline constexpr std::size_t kLstmGates = 4;  // order i, f, c, o
inline constexpr std::size_t kHidden = 200;
inline constexpr std::size_t kActionDim = 1;

inline constexpr std::size_t kLstmParams = kLstmGates * kLstmUnits * (kObsDim + kLstmUnits + 1);
inline constexpr std::size_t dense_params(std::size_t in, std::size_t out) { return in * out + out; }
inline constexpr std::size_t head_params(std::size_t in) {
  return dense_params(in, kHidden) + dense_params(kHidden, kHidden) + dense_params(kHidden, 1);
}
inline constexpr std::size_t kArcPolicyParams = kLstmParams + head_params(kLstmUnits);
inline constexpr std::size_t kArcValueParams = kLstmParams + head_params(kLstmUnits + kActionDim);
inline constexpr std::size_t kDdpgPolicyParams = head_params(kObsDim);
inline constexpr std::size_t kDdpgValueParams = head_params(kObsDim + kActionDim);
static_assert(kArcPolicyParams == 47241, "paper Fig. 5: policy parameters");
static_assert(kArcValueParams == 47441, "paper Fig. 5: value parameters");

// Which policy network a blob holds. ARC: LSTM over the window then the actor
// head; DDPG: the actor head on the newest observation only.
enum class Algorithm : std::uint8_t { kArc = 1, kDdpg = 2 };
// Its name on command lines, in JSON and logs: "arc" or "ddpg".
inline constexpr fw::Named<Algorithm> kAlgorithmNames[] = {{Algorithm::kArc, "arc"}, {Algorithm::kDdpg, "ddpg"}};
constexpr const char* algorithm_name(Algorithm a) { return fw::name_of(kAlgorithmNames, a); }
constexpr bool parse_algorithm(std::string_view name, Algorithm& out) {
  return fw::parse_named(kAlgorithmNames, name, out);
}

// Policy tensors, in blob order. Matrices are row-major [rows = outputs][cols = inputs];
// LSTM matrices stack the gates i, f, c, o along rows (gate g owns rows g*20 .. g*20+19).
enum class Tensor : std::uint8_t {
  kLstmWx = 0,  // [80][12]
  kLstmWh,      // [80][20]
  kLstmB,       // [80][1]
  kDense1W,     // [200][20] (ARC) or [200][12] (DDPG)
  kDense1B,     // [200][1]
  kDense2W,     // [200][200]
  kDense2B,     // [200][1]
  kDense3W,     // [1][200]
  kDense3B,     // [1][1]
  kCount
};
inline constexpr std::size_t kTensorCount = static_cast<std::size_t>(Tensor::kCount);

struct TensorShape {
  std::uint16_t rows;
  std::uint16_t cols;
  constexpr std::size_t size() const { return std::size_t{rows} * cols; }
};

// Shapes per algorithm; a DDPG blob has no LSTM tensors (shape 0 x 0).
inline constexpr std::array<TensorShape, kTensorCount> tensor_shapes(Algorithm a) {
  const bool arc = a == Algorithm::kArc;
  constexpr auto G = static_cast<std::uint16_t>(kLstmGates * kLstmUnits);
  constexpr auto H = static_cast<std::uint16_t>(kHidden);
  const auto in1 = static_cast<std::uint16_t>(arc ? kLstmUnits : kObsDim);
  return {{
      {arc ? G : std::uint16_t{0}, arc ? static_cast<std::uint16_t>(kObsDim) : std::uint16_t{0}},
      {arc ? G : std::uint16_t{0}, arc ? static_cast<std::uint16_t>(kLstmUnits) : std::uint16_t{0}},
      {arc ? G : std::uint16_t{0}, arc ? std::uint16_t{1} : std::uint16_t{0}},
      {H, in1},
      {H, 1},
      {H, H},
      {H, 1},
      {1, H},
      {1, 1},
  }};
}

inline constexpr std::size_t policy_params(Algorithm a) {
  std::size_t n = 0;
  for (const auto& s : tensor_shapes(a)) n += s.size();
  return n;
}
static_assert(policy_params(Algorithm::kArc) == kArcPolicyParams);
static_assert(policy_params(Algorithm::kDdpg) == kDdpgPolicyParams);

// Orbit tracker (orbit_tracker.hpp): remembered surfaces (16 bytes each) and the
// fixed actions a_n = -1, -0.75, ..., +1 it falls back on.
inline constexpr std::size_t kTrackHits = 96;
inline constexpr std::size_t kTrackCandidates = 9;

// Log and console lines (fw::TextLine), characters without the terminator.
inline constexpr std::size_t kTextLineChars = 158;

}  // namespace arcpilot::arch

namespace arcpilot::cfg {

// Physical defaults (SPEC §1, §4). The blob carries the values a policy was
// trained with (see flight_params.hpp); these are what a new blob gets.
inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kSpeed = 3.0;                  // V, m/s
inline constexpr double kDt = 1.0;                     // control period, s
inline constexpr double kActionMax = kPi / 20;         // a_max, rad per tick
inline constexpr double kRayRange = 50.0;              // d_max, m
inline constexpr double kArenaSize = 500.0;            // m, square arena
inline constexpr double kD0Norm = 707.10678118654752;  // 500 * sqrt(2), m
// Ray body angles: beta_i = -pi/2 + i*pi/8, i = 0..8 (i = 4 straight ahead).
inline constexpr double ray_angle(std::size_t i) { return -kPi / 2 + static_cast<double>(i) * kPi / 8; }
// Limiter defaults: above the policy's own range (2 V tan(a_max/2)/dt = 0.4722 m/s^2,
// and a full reversal 0.9444 m/s^2 per tick) so that they only act on faults.
inline constexpr double kLatAccLimit = 0.5;   // m/s^2, airframe
inline constexpr double kLatJerkLimit = 1.0;  // m/s^2 change per tick
// Tracking (SPEC §7, docs/CONTROL.md "Tracking"): APPROACH -> TRACK at capture,
// back only beyond the release distance; the orbit tracker's target-motion filter.
inline constexpr double kCaptureRadius = 20.0;       // d_min2, m
inline constexpr double kTrackRelease = 60.0;        // m: TRACK -> APPROACH beyond this
inline constexpr double kTrackVelocityGain = 0.3;    // low-pass gain per tick on the target velocity estimate
inline constexpr double kTrackTargetSpeedMax = 2.0;  // m/s: estimates beyond this are clipped (SPEC: 0.8)
inline constexpr double kTrackLockError = 0.5;       // m: |d0 - R| within which the orbit locks on
inline constexpr double kTrackModelForget = 0.9;     // per tick: memory of the two turn models' innovations
inline constexpr double kTrackModelSwitch = 0.5;     // the other model takes over below this share of the error
inline constexpr std::size_t kTrackLockSteps = 21;   // actions tried by the arc model's lock, -a_max .. +a_max
inline constexpr double kTrackChordClear = 3.0;      // m: the tick's chord keeps this from every hit
inline constexpr double kTrackJoin = 25.0;           // m: neighbouring ray hits closer than this are one surface
inline constexpr double kTrackKeep = 60.0;           // m: surfaces farther than this are forgotten
inline constexpr double kTrackMerge = 1.0;           // m: a surface this close to a remembered one is a copy
inline constexpr double kTrackOrbitClear = 4.0;      // m: the escape orbit after it, likewise
inline constexpr double kTrackEscapeNear = 2.0;      // m (d_min1): the escape rule weighs nearer ranges as this
// The rule controller's approach (orbit_tracker.hpp): a ray direction is open
// when its range reaches this (or the target, if nearer).
inline constexpr double kRuleOpen = 40.0;  // m
// ... and its guard also admits an action whose escape orbit comes after this
// many straight ticks (a gap narrower than an orbit is flown through this way).
inline constexpr std::array<std::uint8_t, 5> kRuleStraightTicks{3, 6, 10, 15, 20};
// ... and its guard's clearances (the tracker's are kTrackChordClear and
// kTrackOrbitClear): the rays sample a surface 22.5 degrees apart, so more margin
// than the orbit needs (chosen on tuning layouts, docs/RESULTS.md). Defaults: a
// v2 blob carries its own (FlightParams::shield_*).
inline constexpr double kRuleChordClear = 5.0;  // m
inline constexpr double kRuleOrbitClear = 5.0;  // m
// The shield (controller.hpp): after an override the rule controller keeps
// flying until the policy's command has been admitted this many steps in a row
// (the default of FlightParams::shield_hold_steps).
inline constexpr std::uint32_t kShieldHold = 20;
// State machine (SPEC §4).
inline constexpr std::uint32_t kStaleTicks = 3;
// Bus freshness (docs/PROTOCOL.md, "Freshness"). A SYNC is in sequence when its
// tick is 1..kSyncWindow past the last accepted one (7 lost SYNCs tolerated);
// kResyncSyncs out-of-sequence SYNCs in sequence with each other re-anchor, so
// no frame can hold the firmware off the bus for more than that many SYNCs.
inline constexpr std::uint32_t kSyncWindow = 8;
inline constexpr std::uint32_t kResyncSyncs = 3;
// Watchdog: ACTIVE goes to FAILSAFE when no SYNC is accepted for this long
// (kStaleTicks control periods at the default dt).
inline constexpr std::uint32_t kSyncTimeoutUs = kStaleTicks * static_cast<std::uint32_t>(kDt * 1e6);

}  // namespace arcpilot::cfg
