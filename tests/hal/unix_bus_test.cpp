// The Unix-socket bus: several participants in one process and across a fork,
// peers leaving, the hub leaving, stale socket files.
#include <gtest/gtest.h>

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <string>

#include "arcpilot/hal/linux/bus.hpp"
#include "support/temp_dir.hpp"

namespace hal = arcpilot::hal;
namespace host = arcpilot::hal::host;

namespace {

struct TempDir : arcpilot::test::TempDir {
  TempDir() : arcpilot::test::TempDir("arcpilot-hal") {}
};

hal::CanFrame frame(std::uint32_t id, std::uint8_t b0) {
  hal::CanFrame f;
  f.id = id;
  f.dlc = 8;
  f.data[0] = b0;
  f.data[7] = 0x77;
  return f;
}

// Lets the hub relay by polling it briefly.
void pump(host::LinuxCanBus& hub, std::vector<hal::CanFrame>* got = nullptr) {
  hal::CanFrame f;
  while (hub.receive(f, 2000) == hal::RxStatus::kFrame) {
    if (got != nullptr) got->push_back(f);
  }
}

}  // namespace

TEST(HalUnixBus, ThreeParticipantsEachReceiveWhatTheOthersSend) {
  TempDir dir;
  const std::string spec = "unix:" + dir.file("bus.sock");
  std::string error;
  auto a = host::open_bus(spec, error);  // first: the hub
  ASSERT_NE(a, nullptr) << error;
  auto b = a->open_peer(error);
  ASSERT_NE(b, nullptr) << error;
  auto c = host::open_bus(spec, error);
  ASSERT_NE(c, nullptr) << error;
  EXPECT_EQ(a->spec(), spec);
  pump(*a);  // accept both clients

  ASSERT_TRUE(a->send(frame(0x100, 1)));
  ASSERT_TRUE(b->send(frame(0x110, 2)));
  std::vector<hal::CanFrame> at_a;
  pump(*a, &at_a);  // relays b's frame to c
  ASSERT_EQ(at_a.size(), 1u);
  EXPECT_EQ(at_a[0].id, 0x110u);
  EXPECT_EQ(at_a[0].data[0], 2);
  EXPECT_EQ(at_a[0].data[7], 0x77);

  hal::CanFrame f;
  ASSERT_EQ(b->receive(f, 100000), hal::RxStatus::kFrame);
  EXPECT_EQ(f.id, 0x100u);
  EXPECT_EQ(b->receive(f, 1000), hal::RxStatus::kTimeout);  // no echo of its own
  ASSERT_EQ(c->receive(f, 100000), hal::RxStatus::kFrame);
  EXPECT_EQ(f.id, 0x100u);
  ASSERT_EQ(c->receive(f, 100000), hal::RxStatus::kFrame);
  EXPECT_EQ(f.id, 0x110u);
  EXPECT_EQ(c->receive(f, 1000), hal::RxStatus::kTimeout);

  ASSERT_TRUE(c->send(frame(0x111, 3)));
  at_a.clear();
  pump(*a, &at_a);
  ASSERT_EQ(at_a.size(), 1u);
  ASSERT_EQ(b->receive(f, 100000), hal::RxStatus::kFrame);
  EXPECT_EQ(f.id, 0x111u);
  EXPECT_EQ(b->counters().rx, 2u);
  EXPECT_EQ(b->counters().tx, 1u);
}

TEST(HalUnixBus, ClientLeavingDoesNotDisturbTheBus) {
  TempDir dir;
  const std::string spec = "unix:" + dir.file("bus.sock");
  std::string error;
  auto a = host::open_bus(spec, error);
  auto b = host::open_bus(spec, error);
  auto c = host::open_bus(spec, error);
  ASSERT_TRUE(a && b && c) << error;
  pump(*a);
  b.reset();
  ASSERT_TRUE(a->send(frame(0x100, 9)));
  ASSERT_TRUE(a->send(frame(0x100, 10)));
  hal::CanFrame f;
  ASSERT_EQ(c->receive(f, 100000), hal::RxStatus::kFrame);
  EXPECT_EQ(f.data[0], 9);
  ASSERT_EQ(c->receive(f, 100000), hal::RxStatus::kFrame);
  EXPECT_EQ(f.data[0], 10);
}

TEST(HalUnixBus, WhenTheHubLeavesAClientTakesOver) {
  TempDir dir;
  const std::string path = dir.file("bus.sock");
  std::string error;
  auto a = host::open_bus("unix:" + path, error);
  auto b = host::open_bus("unix:" + path, error);
  ASSERT_TRUE(a && b) << error;
  pump(*a);
  a.reset();  // the hub goes; its socket file with it
  hal::CanFrame f;
  EXPECT_EQ(b->receive(f, 20000), hal::RxStatus::kTimeout);  // sees the hang-up, becomes the hub
  auto c = host::open_bus("unix:" + path, error);
  ASSERT_NE(c, nullptr) << error;
  ASSERT_TRUE(c->send(frame(0x120, 5)));
  ASSERT_EQ(b->receive(f, 100000), hal::RxStatus::kFrame);
  EXPECT_EQ(f.id, 0x120u);
  ASSERT_TRUE(b->send(frame(0x121, 6)));
  ASSERT_EQ(c->receive(f, 100000), hal::RxStatus::kFrame);
  EXPECT_EQ(f.id, 0x121u);
}

TEST(HalUnixBus, StaleSocketFileIsReplaced) {
  TempDir dir;
  const std::string path = dir.file("bus.sock");
  {  // a socket file whose owner is gone: bound, never unlinked
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strcpy(addr.sun_path, path.c_str());
    ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
    ::close(fd);
  }
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  std::string error;
  auto a = host::open_bus("unix:" + path, error);
  ASSERT_NE(a, nullptr) << error;
  auto b = host::open_bus("unix:" + path, error);
  ASSERT_NE(b, nullptr) << error;
  ASSERT_TRUE(b->send(frame(0x100, 1)));
  hal::CanFrame f;
  ASSERT_EQ(a->receive(f, 100000), hal::RxStatus::kFrame);
  a.reset();
  b.reset();
  EXPECT_NE(::stat(path.c_str(), &st), 0);  // the last hub removed its file
}

TEST(HalUnixBus, BadPathsExplained) {
  std::string error;
  EXPECT_EQ(host::open_bus("unix:/nonexistent-dir-arcpilot/bus.sock", error), nullptr);
  EXPECT_NE(error.find("/nonexistent-dir-arcpilot/bus.sock"), std::string::npos) << error;
  EXPECT_EQ(host::open_bus("unix:/tmp/" + std::string(200, 'x'), error), nullptr);
  EXPECT_NE(error.find("socket path must be"), std::string::npos) << error;
}

TEST(HalUnixBus, FilterAppliesPerParticipant) {
  TempDir dir;
  const std::string spec = "unix:" + dir.file("bus.sock");
  std::string error;
  auto a = host::open_bus(spec, error);
  auto b = host::open_bus(spec, error);
  ASSERT_TRUE(a && b) << error;
  ASSERT_TRUE(b->set_filter(0x100, 0x700));
  pump(*a);
  ASSERT_TRUE(a->send(frame(0x300, 1)));
  ASSERT_TRUE(a->send(frame(0x1FF, 2)));
  hal::CanFrame f;
  ASSERT_EQ(b->receive(f, 100000), hal::RxStatus::kFrame);
  EXPECT_EQ(f.id, 0x1FFu);
}

// Another process on the bus: the child answers each frame with id + 1 until 0x1FF.
TEST(HalUnixBus, ForkedPeerAnswers) {
  TempDir dir;
  const std::string spec = "unix:" + dir.file("bus.sock");
  std::string error;
  auto hub = host::open_bus(spec, error);
  ASSERT_NE(hub, nullptr) << error;
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    // The fork copied the parent's hub, listening socket included (close-on-exec
    // only helps an exec). Left open, it would keep accepting into a backlog that
    // nobody serves once the parent closes its own copy.
    hub.reset();
    std::string child_error;
    auto me = host::open_bus(spec, child_error);
    if (!me) ::_exit(3);
    hal::CanFrame f;
    int errors = 0;
    for (;;) {
      // kError is "try again" (RxStatus): the hub it first reached may be the
      // one the parent closes, and the bus then reconnects.
      const hal::RxStatus rx = me->receive(f, 5000000);
      if (rx == hal::RxStatus::kError && ++errors < 100) continue;
      if (rx != hal::RxStatus::kFrame) ::_exit(4);
      if (f.id == 0x1FF) ::_exit(0);
      f.id += 1;
      if (!me->send(f)) ::_exit(5);
    }
  }
  hub.reset();  // the child may have connected to it, or be about to: test the reconnect too
  hub = host::open_bus(spec, error);
  ASSERT_NE(hub, nullptr) << error;
  hal::CanFrame f;
  int answers = 0;
  for (std::uint8_t i = 0; i < 100 && answers == i; ++i) {
    // Until the child is on the bus our frames may go nowhere: resend until answered.
    for (int tries = 0; tries < 200; ++tries) {
      ASSERT_TRUE(hub->send(frame(0x100, i)));
      if (hub->receive(f, 10000) == hal::RxStatus::kFrame) {
        ASSERT_EQ(f.id, 0x101u);
        if (f.data[0] == i) {
          ++answers;
          break;
        }
      }
    }
  }
  EXPECT_EQ(answers, 100);
  ASSERT_TRUE(hub->send(frame(0x1FF, 0)));
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

// A fork copies the hub but not its ownership of the path: the copy going away
// must leave the socket file to the parent, or the next participant would start
// a second, disconnected bus. (The race that made ForkedPeerAnswers flaky.)
TEST(HalUnixBus, AForkedCopyOfTheHubLeavesThePathToItsOwner) {
  TempDir dir;
  const std::string path = dir.file("bus.sock");
  std::string error;
  auto hub = host::open_bus("unix:" + path, error);
  ASSERT_NE(hub, nullptr) << error;
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    hub.reset();
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0) << "the child removed the hub's socket file";
  auto late = host::open_bus("unix:" + path, error);
  ASSERT_NE(late, nullptr) << error;
  ASSERT_TRUE(late->send(frame(0x123, 9)));
  std::vector<hal::CanFrame> got;
  pump(*hub, &got);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].id, 0x123u);
}
