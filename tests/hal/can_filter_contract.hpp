// The contract of hal::CanBus::set_filter, one test body for every backend
// (can.hpp: CanFilter). Each test binary instantiates it for its backends:
//   INSTANTIATE_TEST_SUITE_P(Backends, HalCanFilter, ::testing::Values(BusKind::kLoopback, ...));
// The first bus opened sends; its peers (open_peer) receive. No test waits for
// silence: each ends its traffic with a frame that passes, and a transport
// delivers in the order sent, so what was filtered has been filtered by the
// time that last frame comes.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "arcpilot/hal/can.hpp"
#include "arcpilot/hal/linux/bus.hpp"
#include "support/temp_dir.hpp"

namespace arcpilot::test {

enum class BusKind { kLoopback, kUnix, kSocketCanVcan0 };

inline const char* bus_kind_name(BusKind k) {
  switch (k) {
    case BusKind::kLoopback: return "loopback";
    case BusKind::kUnix: return "unix";
    case BusKind::kSocketCanVcan0: return "socketcan_vcan0";
  }
  return "?";
}
inline void PrintTo(BusKind k, std::ostream* os) { *os << bus_kind_name(k); }

namespace can_filter_detail {

inline constexpr std::uint32_t kExt = hal::kCanIdExtendedFlag;
inline constexpr std::uint32_t kRtr = hal::kCanIdRemoteFlag;

inline hal::CanFrame frame(std::uint32_t id, std::uint8_t b0 = 0) {
  hal::CanFrame f;
  f.id = id;
  f.dlc = (id & kRtr) != 0 ? 0 : 8;
  for (std::uint8_t i = 0; i < f.dlc; ++i) f.data[i] = static_cast<std::uint8_t>(b0 + i);
  return f;
}

inline std::string ids_text(const std::vector<std::uint32_t>& ids) {
  std::ostringstream s;
  s << std::hex;
  for (const auto id : ids) s << " 0x" << id;
  return s.str();
}

}  // namespace can_filter_detail

class HalCanFilter : public ::testing::TestWithParam<BusKind> {
 protected:
  void SetUp() override {
    std::string spec;
    switch (GetParam()) {
      case BusKind::kLoopback: spec = "loopback"; break;
      case BusKind::kUnix:
        dir_.emplace("arcpilot-filter");
        spec = "unix:" + dir_->file("bus.sock");
        break;
      case BusKind::kSocketCanVcan0: spec = "socketcan:vcan0"; break;
    }
    // The loopback delivers as it sends; a socket carries a frame well within 2 s.
    wait_us_ = GetParam() == BusKind::kLoopback ? 0 : 2'000'000;
    std::string error;
    tx_ = hal::host::open_bus(spec, error);
    ASSERT_NE(tx_, nullptr) << error;
  }
  std::unique_ptr<hal::host::LinuxCanBus> peer() {
    std::string error;
    auto p = tx_->open_peer(error);
    EXPECT_NE(p, nullptr) << error;
    return p;
  }
  void send(hal::host::LinuxCanBus& from, std::initializer_list<std::uint32_t> ids) {
    for (const auto id : ids) ASSERT_TRUE(from.send(can_filter_detail::frame(id))) << std::hex << id;
  }
  // IDs (with their flag bits) received up to and including `last`; stops early
  // when nothing comes within the wait.
  std::vector<std::uint32_t> receive_until(hal::CanBus& bus, std::uint32_t last,
                                           std::vector<hal::CanFrame>* frames = nullptr) {
    std::vector<std::uint32_t> ids;
    hal::CanFrame f;
    while (bus.receive(f, wait_us_) == hal::RxStatus::kFrame) {
      ids.push_back(f.id);
      if (frames != nullptr) frames->push_back(f);
      if (f.id == last) break;
    }
    return ids;
  }

  std::optional<TempDir> dir_;
  std::uint32_t wait_us_ = 0;
  std::unique_ptr<hal::host::LinuxCanBus> tx_;
};

using can_filter_detail::kExt;
using can_filter_detail::kRtr;
using Ids = std::vector<std::uint32_t>;

TEST_P(HalCanFilter, OpenAfterOpeningDeliversEveryKindOfFrame) {
  auto rx = peer();
  ASSERT_NE(rx, nullptr);
  send(*tx_, {0x300, 0x110 | kExt, 0x1ABCDE0 | kExt, 0x110 | kRtr, 0x7FF, 0x000, 0x100});
  const Ids want{0x300, 0x110 | kExt, 0x1ABCDE0 | kExt, 0x110 | kRtr, 0x7FF, 0x000, 0x100};
  const Ids got = receive_until(*rx, 0x100);
  EXPECT_EQ(got, want) << can_filter_detail::ids_text(got);
}

TEST_P(HalCanFilter, MaskedFilterPassesOnlyMatchingStandardDataFrames) {
  auto rx = peer();
  ASSERT_NE(rx, nullptr);
  ASSERT_TRUE(rx->set_filter(0x100, 0x700));
  // Extended 0x110 and remote 0x110 carry a matching number: still stopped.
  send(*tx_, {0x0FF, 0x100, 0x200, 0x110 | kExt, 0x1FF, 0x110 | kRtr, 0x500, 0x7FF, 0x900 | kExt, 0x11F});
  const Ids got = receive_until(*rx, 0x11F);
  EXPECT_EQ(got, (Ids{0x100, 0x1FF, 0x11F})) << can_filter_detail::ids_text(got);
  const hal::CanCounters c = rx->counters();
  EXPECT_EQ(c.rx, 3u);
  EXPECT_EQ(c.dropped, 0u) << "a filtered frame is not a drop";
  EXPECT_EQ(c.errors, 0u);
}

TEST_P(HalCanFilter, ExactFilterPassesOneIdWithItsData) {
  auto rx = peer();
  ASSERT_NE(rx, nullptr);
  ASSERT_TRUE(rx->set_filter(0x123, 0x7FF));
  ASSERT_TRUE(tx_->send(can_filter_detail::frame(0x456, 0x10)));
  ASSERT_TRUE(tx_->send(can_filter_detail::frame(0x123, 0xA0)));
  send(*tx_, {0x122, 0x124, 0x123 | kExt, 0x123 | kRtr, 0x523});
  ASSERT_TRUE(tx_->send(can_filter_detail::frame(0x123, 0xB0)));
  std::vector<hal::CanFrame> frames;
  receive_until(*rx, 0x123, &frames);
  receive_until(*rx, 0x123, &frames);
  ASSERT_EQ(frames.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(frames[k].id, 0x123u);
    ASSERT_EQ(frames[k].dlc, 8);
    for (int i = 0; i < 8; ++i) EXPECT_EQ(frames[k].data[i], (k == 0 ? 0xA0 : 0xB0) + i) << k << " byte " << i;
  }
}

TEST_P(HalCanFilter, InvalidFilterIsRefusedAndTheOldOneHolds) {
  auto rx = peer();
  ASSERT_NE(rx, nullptr);
  ASSERT_TRUE(rx->set_filter(0x100, 0x700));
  EXPECT_FALSE(rx->set_filter(0x800, 0x700)) << "a 12-bit ID";
  EXPECT_FALSE(rx->set_filter(0x100, 0xF00)) << "a 12-bit mask";
  EXPECT_FALSE(rx->set_filter(0x100 | kExt, 0x700)) << "an extended ID";
  EXPECT_FALSE(rx->set_filter(0x100, 0x700 | kRtr)) << "a flag in the mask";
  send(*tx_, {0x300, 0x110 | kExt, 0x1FF});
  const Ids got = receive_until(*rx, 0x1FF);
  EXPECT_EQ(got, (Ids{0x1FF})) << can_filter_detail::ids_text(got);
}

TEST_P(HalCanFilter, AppliesToFramesAlreadyWaiting) {
  auto rx = peer();
  ASSERT_NE(rx, nullptr);
  send(*tx_, {0x300, 0x301, 0x110 | kExt, 0x302, 0x110});
  // Receiving the first lets the transport queue the rest on the receiving side.
  const Ids first = receive_until(*rx, 0x300);
  ASSERT_EQ(first, (Ids{0x300})) << can_filter_detail::ids_text(first);
  ASSERT_TRUE(rx->set_filter(0x100, 0x700));
  send(*tx_, {0x303, 0x11F});
  const Ids got = receive_until(*rx, 0x11F);
  EXPECT_EQ(got, (Ids{0x110, 0x11F})) << can_filter_detail::ids_text(got);
}

TEST_P(HalCanFilter, EachParticipantHasItsOwnFilter) {
  auto narrow = peer();
  auto wide = peer();
  ASSERT_TRUE(narrow && wide);
  ASSERT_TRUE(narrow->set_filter(0x100, 0x700));
  send(*tx_, {0x300, 0x100});
  EXPECT_EQ(receive_until(*narrow, 0x100), (Ids{0x100}));
  EXPECT_EQ(receive_until(*wide, 0x100), (Ids{0x300, 0x100}));
  // The first participant filters what reaches it, not what it sends.
  ASSERT_TRUE(tx_->set_filter(0x555, 0x7FF));
  send(*tx_, {0x301});
  EXPECT_EQ(receive_until(*wide, 0x301), (Ids{0x301}));
  send(*wide, {0x300, 0x110 | kExt, 0x1FF, 0x555});
  EXPECT_EQ(receive_until(*tx_, 0x555), (Ids{0x555}));
  EXPECT_EQ(receive_until(*narrow, 0x1FF), (Ids{0x1FF}));
}

TEST_P(HalCanFilter, OpeningTheFilterAgainDeliversEverything) {
  auto rx = peer();
  ASSERT_NE(rx, nullptr);
  ASSERT_TRUE(rx->set_filter(0x100, 0x700));
  send(*tx_, {0x300, 0x100});
  EXPECT_EQ(receive_until(*rx, 0x100), (Ids{0x100}));
  ASSERT_TRUE(rx->set_filter(0x100, 0));  // mask 0: wide, whatever the ID
  send(*tx_, {0x300, 0x110 | kExt, 0x110 | kRtr, 0x101});
  const Ids got = receive_until(*rx, 0x101);
  EXPECT_EQ(got, (Ids{0x300, 0x110 | kExt, 0x110 | kRtr, 0x101})) << can_filter_detail::ids_text(got);
}

}  // namespace arcpilot::test
