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
#include "arcpilot/sil/aligned_blob.hpp"
#include "arcpilot/sil/lockstep.hpp"

namespace arcpilot::sil {

// The sensor set and command as the bus carries them: encoded to frames and
// decoded again with the protocol's codec.
fw::SensorSet through_codec(const fw::SensorSet& s);
float through_codec(float a_lat_mps2);

class FlightComputer {
 public:
  virtual ~FlightComputer() = default;
  // One tick: the sensor set goes to the firmware, its command comes back.
  virtual fw::Command exchange(const fw::SensorSet& s, std::uint32_t sim_time_ms, bool new_episode) = 0;
  virtual std::uint64_t missed_deadlines() const { return 0; }
};

// The firmware's Controller in this process.
class InProcessFirmware final : public FlightComputer {
 public:
  // Copies the blob into aligned storage; a rejected blob leaves error() set.
  explicit InProcessFirmware(std::span<const std::uint8_t> blob);
  fw::BlobError error() const { return error_; }
  const fw::Controller& controller() const { return *ctrl_; }
  fw::Command exchange(const fw::SensorSet& s, std::uint32_t sim_time_ms, bool new_episode) override;

 private:
  AlignedBlob flash_;
  std::unique_ptr<fw::Controller> ctrl_;  // large: scratch for both number types
  fw::BlobError error_;
};

// A firmware on the other end of a CAN bus.
class BusFirmware final : public FlightComputer {
 public:
  explicit BusFirmware(Lockstep& lockstep) : lockstep_(lockstep) {}
  fw::Command exchange(const fw::SensorSet& s, std::uint32_t sim_time_ms, bool new_episode) override {
    return lockstep_.exchange(s, sim_time_ms, new_episode);
  }
  std::uint64_t missed_deadlines() const override { return lockstep_.counters().missed_deadlines; }

 private:
  Lockstep& lockstep_;
};

}  // namespace arcpilot::sil
