#include "arcpilot/fw/history.hpp"

#include <gtest/gtest.h>

namespace fw = arcpilot::fw;
using arcpilot::arch::kObsDim;
using arcpilot::arch::kWindow;

namespace {

fw::Observation obs(float v) {
  fw::Observation o{};
  for (std::size_t j = 0; j < kObsDim; ++j) o[j] = v + 0.01f * static_cast<float>(j);
  return o;
}

}  // namespace

TEST(ControlHistory, FirstPushPadsWholeWindowWithO0) {
  fw::History h;
  EXPECT_TRUE(h.empty());
  h.push(obs(1.0f));
  EXPECT_EQ(h.count(), 1u);
  for (std::size_t t = 0; t < kWindow; ++t) EXPECT_EQ(h.window()[t], obs(1.0f)) << t;
}

TEST(ControlHistory, OldestFirstAndPaddingShiftsOut) {
  fw::History h;
  h.push(obs(0.0f));  // o_0
  h.push(obs(1.0f));  // o_1
  h.push(obs(2.0f));  // o_2
  // (o_0, o_0, o_0, o_1, o_2): the padding is o_0 repeated.
  EXPECT_EQ(h.window()[0], obs(0.0f));
  EXPECT_EQ(h.window()[1], obs(0.0f));
  EXPECT_EQ(h.window()[2], obs(0.0f));
  EXPECT_EQ(h.window()[3], obs(1.0f));
  EXPECT_EQ(h.window()[4], obs(2.0f));
  EXPECT_EQ(h.newest(), obs(2.0f));
  for (int t = 3; t < 9; ++t) h.push(obs(static_cast<float>(t)));
  // Pushed o_0..o_8: window is o_4..o_8.
  for (std::size_t t = 0; t < kWindow; ++t) EXPECT_EQ(h.window()[t], obs(static_cast<float>(4 + t))) << t;
  EXPECT_EQ(h.count(), kWindow);
}

TEST(ControlHistory, ResetStartsANewPaddedEpisode) {
  fw::History h;
  for (int t = 0; t < 7; ++t) h.push(obs(static_cast<float>(t)));
  h.reset();
  EXPECT_TRUE(h.empty());
  h.push(obs(42.0f));
  for (std::size_t t = 0; t < kWindow; ++t) EXPECT_EQ(h.window()[t], obs(42.0f)) << t;
  h.push(obs(43.0f));
  EXPECT_EQ(h.window()[3], obs(42.0f));
  EXPECT_EQ(h.window()[4], obs(43.0f));
}
