#include "arcpilot/fw/bus_decoder.hpp"

namespace arcpilot::fw {
namespace {

// Signed distance a - b on the 16-bit tick circle.
int tick16_diff(std::uint16_t a, std::uint16_t b) {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>(a - b));
}

}  // namespace

FeedResult BusDecoder::feed(const hal::CanFrame& frame) {
  ++counters_.frames;
  const proto::MessageDef* def = nullptr;
  switch (proto::validate(frame, def)) {
    case proto::DecodeStatus::kOk: break;
    case proto::DecodeStatus::kUnknownId: return reject(counters_.unknown_id);
    case proto::DecodeStatus::kWrongDlc: return reject(counters_.wrong_dlc);
    case proto::DecodeStatus::kOutOfRange: return reject(counters_.out_of_range);
  }
  switch (def->id) {
    case proto::id::kNav: {
      proto::NavMsg m;
      (void)proto::decode(frame, m);  // validated above
      const FeedResult r = on_sensor(m.tick16, kNavBit);
      if (r == FeedResult::kStored) {
        pending_.psi_rad = m.psi_rad;
        pending_.speed_mps = m.speed_mps;
      }
      return r;
    }
    case proto::id::kTarget: {
      proto::TargetMsg m;
      (void)proto::decode(frame, m);
      const FeedResult r = on_sensor(m.tick16, kTargetBit);
      if (r == FeedResult::kStored) {
        pending_.chi_rad = m.chi_rad;
        pending_.d0_m = m.d0_m;
      }
      return r;
    }
    case proto::id::kRangesA:
    case proto::id::kRangesB:
    case proto::id::kRangesC: {
      proto::RangesMsg m;
      (void)proto::decode(frame, m);
      const FeedResult r = on_sensor(m.tick16, static_cast<std::uint8_t>(kRangesBit0 << m.group));
      if (r == FeedResult::kStored) {
        for (std::size_t i = 0; i < proto::kRangesPerFrame; ++i) {
          pending_.ranges_m[m.group * proto::kRangesPerFrame + i] = m.d_m[i];
        }
      }
      return r;
    }
    case proto::id::kSync: {
      proto::SyncMsg m;
      (void)proto::decode(frame, m);
      return on_sync(m);
    }
    default: return reject(counters_.foreign);
  }
}

FeedResult BusDecoder::on_sensor(std::uint16_t tick16, std::uint8_t bit) {
  // A frame for a tick whose SYNC has passed (within the window behind it) is too late to be used.
  if (have_sync_) {
    const int d = tick16_diff(tick16, proto::tick16(sync_.tick));
    if (d <= 0 && d > -static_cast<int>(cfg::kSyncWindow)) return reject(counters_.late);
  }
  if (pending_bits_ != 0) {
    if (tick16 != pending_tick16_) {  // another tick began before this set was synced: never mix them
      ++counters_.mixed_sets;
      pending_bits_ = 0;
    } else if ((pending_bits_ & bit) != 0) {
      return reject(counters_.duplicate);  // keep the first copy
    }
  }
  if (pending_bits_ == 0) {
    pending_ = SensorSet{};
    pending_tick16_ = tick16;
  }
  pending_bits_ = static_cast<std::uint8_t>(pending_bits_ | bit);
  ++counters_.accepted;
  return FeedResult::kStored;
}

bool BusDecoder::resync_candidate(std::uint32_t tick) {
  const std::uint32_t step = tick - candidate_tick_;  // modulo 2^32
  candidate_run_ = (candidate_run_ != 0 && step >= 1 && step <= cfg::kSyncWindow) ? candidate_run_ + 1 : 1;
  candidate_tick_ = tick;
  return candidate_run_ >= cfg::kResyncSyncs;
}

FeedResult BusDecoder::on_sync(const proto::SyncMsg& s) {
  if (have_sync_) {
    const std::uint32_t ahead = s.tick - sync_.tick;  // modulo 2^32: the tick may wrap
    if (ahead == 0) return reject(counters_.duplicate);
    if (ahead > cfg::kSyncWindow) {
      const bool new_episode = (s.flags & proto::kSyncNewEpisode) != 0;
      if (!resync_candidate(s.tick) && !new_episode) return reject(counters_.out_of_sequence);
      ++counters_.resyncs;
    }
  }
  candidate_run_ = 0;
  ++counters_.accepted;
  sync_ = s;
  have_sync_ = true;
  const std::uint16_t t16 = proto::tick16(s.tick);
  const bool complete = pending_bits_ == kAllBits && pending_tick16_ == t16;
  // A set for a tick just ahead survives (its SYNC is still to come); anything else is spent.
  const int lead = tick16_diff(pending_tick16_, t16);
  if (lead <= 0 || lead > static_cast<int>(cfg::kSyncWindow)) pending_bits_ = 0;
  if (!complete) {
    ++counters_.syncs_stale;
    return FeedResult::kStale;
  }
  out_ = pending_;
  out_.tick = s.tick;
  ++counters_.syncs_fresh;
  return FeedResult::kFresh;
}

}  // namespace arcpilot::fw
