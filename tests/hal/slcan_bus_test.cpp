// The "slcan:PATH" backend against an slcan::Device on the other end of a pty
// pair and of a Unix stream socket (as QEMU's -chardev socket,server=on offers
// the board's UART): the start sequence, frames both ways, the filter,
// timeouts, garbage from the peer, the peer hanging up, open errors.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "arcpilot/hal/linux/bus.hpp"
#include "arcpilot/hal/linux/slcan_bus.hpp"
#include "arcpilot/hal/slcan/device.hpp"
#include "support/temp_dir.hpp"

namespace hal = arcpilot::hal;
namespace host = arcpilot::hal::host;
namespace slcan = arcpilot::hal::slcan;

namespace {

using Clock = std::chrono::steady_clock;

// The adapter: a Device on a thread, answering what the backend writes to fd
// and writing what the test queues. With listen_fd >= 0 it first accepts one
// connection there.
class DevicePeer {
 public:
  DevicePeer(int fd, int listen_fd, bool open_at_boot)
      : fd_(fd), listen_fd_(listen_fd), dev_(open_at_boot), thread_([this] { run(); }) {}
  ~DevicePeer() { stop(); }

  void send_text(const std::string& text) {
    const std::lock_guard<std::mutex> lock(mu_);
    outbox_ += text;
  }
  void send_frame(const hal::CanFrame& f) {
    char buf[slcan::kFrameTextMax];
    const std::size_t n = slcan::encode_frame(f, buf, sizeof buf);
    ASSERT_GT(n, 0u);
    send_text(std::string(buf, n));
  }
  // Feeds text to the Device as if it came over the line; its replies are not sent.
  void inject(const std::string& text) {
    const std::lock_guard<std::mutex> lock(mu_);
    for (const char c : text) {
      char r[slcan::kReplyMax];
      hal::CanFrame f;
      bool ready = false;
      (void)dev_.feed(static_cast<std::uint8_t>(c), r, sizeof r, f, ready);
    }
  }
  std::vector<hal::CanFrame> frames() {
    const std::lock_guard<std::mutex> lock(mu_);
    return frames_;
  }
  std::string replies() {
    const std::lock_guard<std::mutex> lock(mu_);
    return replies_;
  }
  bool wait_frames(std::size_t n) {
    const auto until = Clock::now() + std::chrono::seconds(5);
    while (Clock::now() < until) {
      if (frames().size() >= n) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return false;
  }
  // Hangs up: stops the thread and closes its end.
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  slcan::DeviceCounters counters() {
    const std::lock_guard<std::mutex> lock(mu_);
    return dev_.counters();
  }

 private:
  void run() {
    if (listen_fd_ >= 0) {
      pollfd p{listen_fd_, POLLIN, 0};
      while (!stop_ && ::poll(&p, 1, 5) <= 0) {
      }
      if (stop_) return;
      fd_ = ::accept(listen_fd_, nullptr, nullptr);
      if (fd_ < 0) return;
    }
    while (!stop_) {
      std::string out;
      {
        const std::lock_guard<std::mutex> lock(mu_);
        out.swap(outbox_);
      }
      if (!out.empty()) write_all(out);
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 2) <= 0) continue;
      std::uint8_t buf[256];
      const ssize_t n = ::read(fd_, buf, sizeof buf);
      if (n <= 0) {
        if ((p.revents & POLLHUP) != 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
        continue;
      }
      std::string reply;
      for (ssize_t i = 0; i < n; ++i) {
        char r[slcan::kReplyMax];
        hal::CanFrame f;
        bool ready = false;
        const std::lock_guard<std::mutex> lock(mu_);
        const std::size_t k = dev_.feed(buf[i], r, sizeof r, f, ready);
        reply.append(r, k);
        replies_.append(r, k);
        if (ready) frames_.push_back(f);
      }
      write_all(reply);
    }
  }
  void write_all(const std::string& s) {
    std::size_t done = 0;
    while (done < s.size()) {
      const ssize_t w = ::write(fd_, s.data() + done, s.size() - done);
      if (w <= 0) return;
      done += static_cast<std::size_t>(w);
    }
  }

  int fd_;
  int listen_fd_;
  std::mutex mu_;
  slcan::Device dev_;
  std::string outbox_;
  std::string replies_;
  std::vector<hal::CanFrame> frames_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

hal::CanFrame frame(std::uint32_t id, std::uint8_t dlc, std::uint8_t seed) {
  hal::CanFrame f;
  f.id = id;
  f.dlc = dlc;
  if ((id & hal::kCanIdRemoteFlag) == 0) {
    for (std::uint8_t i = 0; i < dlc; ++i) f.data[i] = static_cast<std::uint8_t>(seed + i);
  }
  return f;
}

bool same(const hal::CanFrame& a, const hal::CanFrame& b) {
  return a.id == b.id && a.dlc == b.dlc && std::memcmp(a.data, b.data, sizeof a.data) == 0;
}

// Receives until n frames came (or 5 s passed), then until 20 ms of quiet, so
// that extra frames show too. The line keeps order: once the last frame sent is
// in, everything sent before it has been decoded and counted.
std::vector<hal::CanFrame> receive_n(hal::CanBus& bus, std::size_t n) {
  std::vector<hal::CanFrame> got;
  hal::CanFrame f;
  const auto until = Clock::now() + std::chrono::seconds(5);
  while (got.size() < n && Clock::now() < until) {
    if (bus.receive(f, 10000) == hal::RxStatus::kFrame) got.push_back(f);
  }
  while (bus.receive(f, 20000) == hal::RxStatus::kFrame) got.push_back(f);
  return got;
}

// Keeps receiving (frames are dropped) until pred() holds or 5 s passed.
template <class Pred>
bool pump_until(hal::CanBus& bus, Pred pred) {
  hal::CanFrame f;
  const auto until = Clock::now() + std::chrono::seconds(5);
  while (!pred() && Clock::now() < until) (void)bus.receive(f, 10000);
  return pred();
}

enum class Line { kPty, kSocket };

// One end for the backend (a path) and one for the peer (an fd, or a listening socket).
struct Link {
  explicit Link(Line line) {
    if (line == Line::kPty) {
      peer_fd = ::posix_openpt(O_RDWR | O_NOCTTY);
      if (peer_fd < 0 || ::grantpt(peer_fd) != 0 || ::unlockpt(peer_fd) != 0) throw std::runtime_error("no pty");
      path = ::ptsname(peer_fd);
    } else {
      path = dir.file("uart.sock");
      listen_fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
      sockaddr_un addr{};
      addr.sun_family = AF_UNIX;
      std::strncpy(addr.sun_path, path.c_str(), sizeof addr.sun_path - 1);
      if (::bind(listen_fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0 ||
          ::listen(listen_fd, 1) != 0) {
        throw std::runtime_error("no socket");
      }
    }
  }
  ~Link() {
    if (listen_fd >= 0) ::close(listen_fd);
  }
  std::unique_ptr<DevicePeer> peer(bool open_at_boot) {
    auto p = std::make_unique<DevicePeer>(peer_fd, listen_fd, open_at_boot);
    peer_fd = -1;  // the peer owns it
    return p;
  }
  arcpilot::test::TempDir dir{"arcpilot-slcan"};
  std::string path;
  int peer_fd = -1;
  int listen_fd = -1;
};

class SlcanBus : public ::testing::TestWithParam<Line> {};

std::unique_ptr<host::SlcanBus> open_on(const Link& link) {
  std::string error;
  auto bus = host::open_slcan(link.path, error);
  EXPECT_NE(bus, nullptr) << error;
  return bus;
}

}  // namespace

TEST_P(SlcanBus, StartSequenceOpensAClosedAdapterAndFramesFlowBothWays) {
  for (const bool open_at_boot : {false, true}) {
    Link link(GetParam());
    auto peer = link.peer(open_at_boot);
    std::string error;
    auto bus = host::open_bus("slcan:" + link.path, error);
    ASSERT_NE(bus, nullptr) << error;
    EXPECT_EQ(bus->spec(), "slcan:" + link.path);
    auto* sl = dynamic_cast<host::SlcanBus*>(bus.get());
    ASSERT_NE(sl, nullptr);
    EXPECT_EQ(sl->link_counters().start_replies, 3u);  // C, S6, O: all CR
    EXPECT_EQ(sl->link_counters().start_refused, 0u);
    EXPECT_EQ(peer->replies(), "\r\r\r");

    const hal::CanFrame out[] = {frame(0x123, 8, 1), frame(0x7FF, 0, 0),
                                 frame(0x1ABCDEF0 | hal::kCanIdExtendedFlag, 3, 9),
                                 frame(0x042 | hal::kCanIdRemoteFlag, 4, 0)};
    for (const auto& f : out) EXPECT_TRUE(bus->send(f));
    ASSERT_TRUE(peer->wait_frames(4));
    const auto at_peer = peer->frames();
    for (std::size_t i = 0; i < 4; ++i) EXPECT_TRUE(same(at_peer[i], out[i])) << i;
    EXPECT_EQ(bus->counters().tx, 4u);

    const hal::CanFrame in[] = {frame(0x100, 8, 0x50), frame(0x1FFFFFFF | hal::kCanIdExtendedFlag, 8, 0xF0),
                                frame(0x001, 1, 7)};
    for (const auto& f : in) peer->send_frame(f);
    const auto got = receive_n(*bus, 3);
    ASSERT_EQ(got.size(), 3u);
    for (std::size_t i = 0; i < 3; ++i) EXPECT_TRUE(same(got[i], in[i])) << i;
    EXPECT_EQ(bus->counters().rx, 3u);
    // z, z, Z, z: counted, never delivered.
    EXPECT_TRUE(pump_until(*bus, [&] { return sl->link_counters().acks == 4; })) << sl->link_counters().acks;
    EXPECT_EQ(bus->counters().errors, 0u);
    EXPECT_EQ(bus->counters().dropped, 0u);
  }
}

TEST_P(SlcanBus, TheFilterHoldsForFramesFromTheLine) {
  Link link(GetParam());
  auto peer = link.peer(true);
  auto bus = open_on(link);
  ASSERT_NE(bus, nullptr);
  EXPECT_FALSE(bus->set_filter(0x800, 0x7FF));
  ASSERT_TRUE(bus->set_filter(0x100, 0x7F0));
  peer->send_frame(frame(0x105, 2, 1));
  peer->send_frame(frame(0x205, 2, 2));
  peer->send_frame(frame(0x105 | hal::kCanIdExtendedFlag, 2, 3));
  peer->send_frame(frame(0x105 | hal::kCanIdRemoteFlag, 2, 0));
  peer->send_frame(frame(0x10F, 1, 4));
  const auto got = receive_n(*bus, 2);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].id, 0x105u);
  EXPECT_EQ(got[1].id, 0x10Fu);
  EXPECT_EQ(bus->counters().dropped, 0u);  // filtered frames are not counted
  ASSERT_TRUE(bus->set_filter(0, 0));
  peer->send_frame(frame(0x105 | hal::kCanIdExtendedFlag, 2, 3));
  const auto open = receive_n(*bus, 1);
  ASSERT_EQ(open.size(), 1u);
  EXPECT_EQ(open[0].id, 0x105u | hal::kCanIdExtendedFlag);
}

TEST_P(SlcanBus, ReceiveHonoursItsTimeout) {
  Link link(GetParam());
  auto peer = link.peer(true);
  auto bus = open_on(link);
  ASSERT_NE(bus, nullptr);
  hal::CanFrame f;
  auto t0 = Clock::now();
  EXPECT_EQ(bus->receive(f, 0), hal::RxStatus::kTimeout);
  EXPECT_LT(Clock::now() - t0, std::chrono::milliseconds(500));
  t0 = Clock::now();
  EXPECT_EQ(bus->receive(f, 30000), hal::RxStatus::kTimeout);
  const auto waited = Clock::now() - t0;
  EXPECT_GE(waited, std::chrono::milliseconds(29));
  EXPECT_LT(waited, std::chrono::seconds(2));
  // Acks and BELs arriving meanwhile do not end the wait with a frame.
  peer->send_text("z\r\r");
  EXPECT_EQ(bus->receive(f, 30000), hal::RxStatus::kTimeout);
  EXPECT_EQ(bus->counters().errors, 0u);
}

TEST_P(SlcanBus, GarbageFromThePeerIsCountedAndSurvived) {
  Link link(GetParam());
  auto peer = link.peer(true);
  auto bus = open_on(link);
  ASSERT_NE(bus, nullptr);
  auto* sl = bus.get();
  std::string garbage = std::string(100, 'T') + "\r";  // overlong
  garbage += std::string("t12\x01\xff") + "0\r";       // binary
  garbage += "t8000\rt1239\rt1232AA\rQ\rV1013\r";      // malformed x3, unknown, a reply we never asked for
  garbage += "\a";                                     // an error reply
  garbage += "\rt3218CAFEBABE01020304\r";
  peer->send_text(garbage);
  const auto got = receive_n(*bus, 1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].id, 0x321u);
  EXPECT_EQ(got[0].data[3], 0xBE);
  EXPECT_EQ(sl->link_counters().bad_lines, 7u);
  EXPECT_EQ(bus->counters().dropped, 7u);
  EXPECT_EQ(sl->link_counters().bells, 1u);
  EXPECT_EQ(bus->counters().errors, 1u);
  const auto dc = sl->link_counters().decoder;
  EXPECT_EQ(dc.overlong, 1u);
  EXPECT_EQ(dc.binary, 1u);
  EXPECT_EQ(dc.malformed, 3u);
  EXPECT_EQ(dc.unknown, 1u);
  // The line still works both ways.
  EXPECT_TRUE(bus->send(frame(0x55, 1, 5)));
  ASSERT_TRUE(peer->wait_frames(1));
}

TEST_P(SlcanBus, AFrameTheAdapterRefusesCountsAnError) {
  Link link(GetParam());
  auto peer = link.peer(true);
  auto bus = open_on(link);
  ASSERT_NE(bus, nullptr);
  peer->inject("C\r");                        // the adapter's channel closes behind the backend's back
  EXPECT_TRUE(bus->send(frame(0x10, 0, 0)));  // written: the refusal comes back later
  EXPECT_TRUE(pump_until(*bus, [&] { return bus->link_counters().bells == 1; }));
  EXPECT_EQ(peer->counters().dropped_closed, 1u);
  EXPECT_EQ(bus->counters().errors, 1u);
  EXPECT_TRUE(peer->frames().empty());
}

TEST_P(SlcanBus, APeerThatHangsUpIsAnErrorNotACrash) {
  Link link(GetParam());
  auto peer = link.peer(true);
  auto bus = open_on(link);
  ASSERT_NE(bus, nullptr);
  peer->send_frame(frame(0x100, 1, 1));
  hal::CanFrame f;
  ASSERT_EQ(bus->receive(f, 1000000), hal::RxStatus::kFrame);
  peer->stop();
  EXPECT_EQ(bus->receive(f, 1000000), hal::RxStatus::kError);
  const std::uint32_t errors = bus->counters().errors;
  EXPECT_GE(errors, 1u);
  EXPECT_EQ(bus->receive(f, 1000), hal::RxStatus::kError);  // and stays so, counted each time
  EXPECT_EQ(bus->counters().errors, errors + 1);
  EXPECT_FALSE(bus->send(frame(0x100, 1, 1)));
  EXPECT_EQ(bus->counters().errors, errors + 2);
}

INSTANTIATE_TEST_SUITE_P(Lines, SlcanBus, ::testing::Values(Line::kPty, Line::kSocket),
                         [](const ::testing::TestParamInfo<Line>& p) {
                           return p.param == Line::kPty ? "Pty" : "Socket";
                         });

TEST(SlcanBusOpen, BadPathsGetSpecificErrors) {
  arcpilot::test::TempDir dir("arcpilot-slcan");
  std::string error;
  EXPECT_EQ(host::open_bus("slcan:", error), nullptr);
  EXPECT_NE(error.find("missing path"), std::string::npos) << error;
  EXPECT_EQ(host::open_bus("slcan", error), nullptr);
  EXPECT_NE(error.find("missing path"), std::string::npos) << error;
  EXPECT_EQ(host::open_bus("slcan:" + dir.file("absent"), error), nullptr);
  EXPECT_NE(error.find("No such file"), std::string::npos) << error;
  const std::string plain = dir.file("plain.txt");
  std::ofstream(plain) << "t1230\r";
  EXPECT_EQ(host::open_bus("slcan:" + plain, error), nullptr);
  EXPECT_NE(error.find("neither a tty nor a Unix socket"), std::string::npos) << error;
  EXPECT_EQ(host::open_bus("slcan:/dev/zero", error), nullptr);
  EXPECT_NE(error.find("not a tty"), std::string::npos) << error;
  // A socket file nobody listens on (a QEMU that is not running).
  const std::string dead = dir.file("dead.sock");
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, dead.c_str(), sizeof addr.sun_path - 1);
  ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr), 0);
  ::close(fd);
  EXPECT_EQ(host::open_bus("slcan:" + dead, error), nullptr);
  EXPECT_NE(error.find("cannot connect"), std::string::npos) << error;
}

TEST(SlcanBusOpen, OneParticipantPerLineAndInvalidFramesAreDropped) {
  Link link(Line::kPty);
  auto peer = link.peer(true);
  auto bus = open_on(link);
  ASSERT_NE(bus, nullptr);
  std::string error;
  EXPECT_EQ(bus->open_peer(error), nullptr);
  EXPECT_NE(error.find("no second participant"), std::string::npos) << error;
  hal::CanFrame bad = frame(0x123, 8, 0);
  bad.dlc = 9;
  EXPECT_FALSE(bus->send(bad));
  EXPECT_FALSE(bus->send(frame(0x800, 0, 0)));
  EXPECT_EQ(bus->counters().dropped, 2u);
  EXPECT_EQ(bus->counters().tx, 0u);
}

TEST(SlcanBusOpen, AnAdapterThatRefusesTheStartCommandsStillOpens) {
  // A peer that answers BEL to everything: the three refusals are swallowed, not errors.
  Link link(Line::kPty);
  std::atomic<bool> stop{false};
  const int fd = link.peer_fd;
  std::thread bell([&] {
    while (!stop) {
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, 2) <= 0) continue;
      char buf[64];
      const ssize_t n = ::read(fd, buf, sizeof buf);
      for (ssize_t i = 0; i < n; ++i) {
        if (buf[i] == '\r' && i > 0 && buf[i - 1] != '\r') (void)::write(fd, "\a", 1);
      }
    }
  });
  std::string error;
  auto bus = host::open_slcan(link.path, error);
  stop = true;
  bell.join();
  ::close(fd);
  ASSERT_NE(bus, nullptr) << error;
  EXPECT_EQ(bus->link_counters().start_refused, bus->link_counters().start_replies);
  EXPECT_GE(bus->link_counters().start_replies, 1u);
  EXPECT_EQ(bus->counters().errors, 0u);
}
