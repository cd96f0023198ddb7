// Raw AF_CAN sockets on vcan0 (run where vcan0 exists: the host, or the runner's VM):
// a kernel filter, and a frame round trip between two sockets.
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>

namespace {

constexpr const char* kIface = "vcan0";
constexpr int kWaitMs = 2000;    // a frame on a local vcan arrives well within this
constexpr int kSilenceMs = 200;  // how long "nothing more arrives" is watched

// One raw CAN socket bound to vcan0; closes itself.
class RawSocket {
 public:
  RawSocket() {
    fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
    if (fd_ < 0) {
      error_ = std::string("socket(PF_CAN): ") + std::strerror(errno);
      return;
    }
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = static_cast<int>(::if_nametoindex(kIface));
    if (addr.can_ifindex == 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
      error_ = std::string("bind to ") + kIface + ": " + std::strerror(errno);
    }
  }
  ~RawSocket() {
    if (fd_ >= 0) ::close(fd_);
  }
  RawSocket(const RawSocket&) = delete;
  RawSocket& operator=(const RawSocket&) = delete;

  const std::string& error() const { return error_; }

  bool only_accept(canid_t id) {
    can_filter filter{};
    filter.can_id = id;
    filter.can_mask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
    return ::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, &filter, sizeof filter) == 0;
  }

  bool send(canid_t id, const std::uint8_t* data, std::uint8_t dlc) {
    can_frame frame{};
    frame.can_id = id;
    frame.can_dlc = dlc;
    std::memcpy(frame.data, data, dlc);
    return ::write(fd_, &frame, sizeof frame) == static_cast<ssize_t>(sizeof frame);
  }

  // True with the frame when one arrives within timeout_ms.
  bool receive(can_frame& frame, int timeout_ms) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) != 1) return false;
    return ::read(fd_, &frame, sizeof frame) == static_cast<ssize_t>(sizeof frame);
  }

 private:
  int fd_ = -1;
  std::string error_;
};

TEST(Vcan0, IsAnUpCanInterface) {
  std::ifstream type("/sys/class/net/vcan0/type");
  int arphrd = 0;
  ASSERT_TRUE(type >> arphrd) << "no /sys/class/net/vcan0: vcan0 does not exist";
  EXPECT_EQ(arphrd, 280);  // ARPHRD_CAN
  std::ifstream flags("/sys/class/net/vcan0/flags");
  unsigned value = 0;
  ASSERT_TRUE(flags >> std::hex >> value);
  EXPECT_NE(value & 1u, 0u) << "vcan0 is down";  // IFF_UP
}

TEST(RawSocket, FilteredFrameMakesARoundTripBetweenTwoSockets) {
  RawSocket a;
  RawSocket b;
  ASSERT_TRUE(a.error().empty()) << a.error();
  ASSERT_TRUE(b.error().empty()) << b.error();
  ASSERT_TRUE(b.only_accept(0x123)) << std::strerror(errno);

  const std::uint8_t other[2] = {0x01, 0x02};
  const std::uint8_t request[4] = {0xDE, 0xAD, 0xBE, 0xEF};
  ASSERT_TRUE(a.send(0x456, other, 2)) << std::strerror(errno);
  ASSERT_TRUE(a.send(0x123, request, 4)) << std::strerror(errno);

  can_frame got{};
  ASSERT_TRUE(b.receive(got, kWaitMs)) << "0x123 never reached the second socket";
  EXPECT_EQ(got.can_id, 0x123u) << "the filter let another ID through";
  ASSERT_EQ(got.can_dlc, 4);
  EXPECT_EQ(std::memcmp(got.data, request, 4), 0);
  EXPECT_FALSE(b.receive(got, kSilenceMs)) << "the filter let ID 0x" << std::hex << got.can_id << " through";

  // The reply goes back; `a` has no filter, and does not see its own frames (the
  // default), so the reply is the next thing it reads.
  const std::uint8_t reply[3] = {0xCA, 0xFE, 0x01};
  ASSERT_TRUE(b.send(0x124, reply, 3)) << std::strerror(errno);
  ASSERT_TRUE(a.receive(got, kWaitMs)) << "the reply never reached the first socket";
  EXPECT_EQ(got.can_id, 0x124u);
  ASSERT_EQ(got.can_dlc, 3);
  EXPECT_EQ(std::memcmp(got.data, reply, 3), 0);
}

}  // namespace
