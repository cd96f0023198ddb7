// How an episode reaches the firmware: in process (the controller called
// directly, every value rounded through the CAN fields exactly as the bus would)
// or over a CAN bus in lockstep. The episode loop is the same for both, which is
// why `arcpilot eval` and `arcpilot sil` agree tick for tick.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "arcpilot/fw/controller.hpp"
#include "arcpilot/fw/types.hpp"
#include "arcpilot/sil/lockstep.hpp"
#include "arcpilot/tools/aligned_blob.hpp"
#include "arcpilot/tools/error.hpp"

namespace arcpilot::sil {

// The sensor set and command as the bus carries them: encoded to frames and
// decoded again with the protocol's codec.
fw::SensorSet through_codec(const fw::SensorSet& s);
float through_codec(float a_lat_mps2);

// What a shield did with the latest exchange's command (the trajectory CSV's
// `shield` column): none (no shield, or not known here), pass or override.
enum class ShieldState : std::uint8_t { kNone = 0, kPass, kOverride };
const char* shield_state_name(ShieldState s);  // "", "pass", "override"

class FlightComputer {
 public:
  virtual ~FlightComputer() = default;
  // One tick: the sensor set goes to the firmware, its command comes back.
  virtual fw::Command exchange(const fw::SensorSet& s, std::uint32_t sim_time_ms, bool new_episode) = 0;
  virtual std::uint64_t missed_deadlines() const { return 0; }
  virtual ShieldState shield_state() const { return ShieldState::kNone; }
};

// The firmware's Controller in this process.
class InProcessFirmware final : public FlightComputer {
 public:
  // Copies the blob into aligned storage; a rejected blob leaves error() set.
  explicit InProcessFirmware(std::span<const std::uint8_t> blob);
  fw::BlobError error() const { return error_; }
  const fw::Controller& controller() const { return *ctrl_; }
  void set_tracker(fw::TrackerKind k) { ctrl_->set_tracker(k); }
  void set_controller(fw::ControllerKind k) { ctrl_->set_controller(k); }
  void set_shield(bool on) { ctrl_->set_shield(on); }
  void set_candidate_source(fw::CandidateSource* src) { ctrl_->set_candidate_source(src); }
  fw::Command exchange(const fw::SensorSet& s, std::uint32_t sim_time_ms, bool new_episode) override;
  // The firmware's shield, read from its status (exact: in process).
  ShieldState shield_state() const override;

 private:
  tools::AlignedBlob flash_;
  std::unique_ptr<fw::Controller> ctrl_;  // large: scratch for both number types
  fw::BlobError error_;
};

// The firmware stopped answering: this many deadlines missed in a row.
struct FirmwareUnresponsive : tools::Error {
  using tools::Error::Error;
};

// A firmware on the other end of a CAN bus. A single missed deadline holds the
// last command (SPEC §5); `max_consecutive_misses` in a row mean a hung or
// vanished firmware, and throw FirmwareUnresponsive.
class BusFirmware final : public FlightComputer {
 public:
  explicit BusFirmware(Lockstep& lockstep, std::uint32_t max_consecutive_misses = 10)
      : lockstep_(lockstep), max_misses_(max_consecutive_misses) {}
  fw::Command exchange(const fw::SensorSet& s, std::uint32_t sim_time_ms, bool new_episode) override;
  std::uint64_t missed_deadlines() const override { return lockstep_.counters().missed_deadlines; }

 private:
  Lockstep& lockstep_;
  std::uint32_t max_misses_;
};

}  // namespace arcpilot::sil
