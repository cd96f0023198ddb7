#include "socketcan.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "arcpilot/hal/linux/can_frame_linux.hpp"
#include "poll_util.hpp"

namespace arcpilot::hal::host {
namespace {

constexpr const char* kCreateVcan =
    "sudo modprobe vcan && sudo ip link add dev vcan0 type vcan && sudo ip link set up vcan0";
constexpr std::uint64_t kSendWaitUs = 10000;  // wait this long for TX queue space before dropping

class SocketCanBus final : public LinuxCanBus {
 public:
  SocketCanBus(int fd, std::string iface) : fd_(fd), iface_(std::move(iface)), spec_("socketcan:" + iface_) {}
  ~SocketCanBus() override { ::close(fd_); }

  bool send(const CanFrame& frame) override {
    struct can_frame f {};
    if (!to_linux(frame, f)) {
      ++counters_.dropped;
      return false;
    }
    const std::uint64_t deadline = detail::mono_us() + kSendWaitUs;
    for (;;) {
      const ssize_t n = ::send(fd_, &f, sizeof f, MSG_DONTWAIT);
      if (n == static_cast<ssize_t>(sizeof f)) {
        ++counters_.tx;
        return true;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && (errno == EAGAIN || errno == ENOBUFS)) {
        pollfd p{fd_, POLLOUT, 0};
        if (detail::poll_until(&p, 1, deadline) > 0) continue;
        ++counters_.dropped;  // TX queue stayed full
        return false;
      }
      ++counters_.errors;  // ENETDOWN and friends
      return false;
    }
  }

  RxStatus receive(CanFrame& out, std::uint32_t timeout_us) override {
    const std::uint64_t deadline = detail::mono_us() + timeout_us;
    for (;;) {
      pollfd p{fd_, POLLIN, 0};
      const int r = detail::poll_until(&p, 1, deadline);
      if (r == 0 || (r < 0 && errno == EINTR)) return RxStatus::kTimeout;
      if (r < 0) {
        ++counters_.errors;
        return RxStatus::kError;
      }
      struct can_frame f {};
      alignas(cmsghdr) char control[CMSG_SPACE(sizeof(std::uint32_t))];
      iovec iov{&f, sizeof f};
      msghdr msg{};
      msg.msg_iov = &iov;
      msg.msg_iovlen = 1;
      msg.msg_control = control;
      msg.msg_controllen = sizeof control;
      const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
      if (n < 0 && (errno == EAGAIN || errno == EINTR)) continue;
      if (n < 0) {
        ++counters_.errors;
        return RxStatus::kError;
      }
      read_overflow(msg);
      if (n != static_cast<ssize_t>(sizeof f)) {
        ++counters_.dropped;  // not a classic frame (CAN FD is not enabled)
        continue;
      }
      CanFrame frame;
      if (from_linux(f, frame) == LinuxFrameKind::kError) {
        ++counters_.errors;
        continue;
      }
      // The kernel filters what arrives from now on; frames it queued under
      // the previous filter are checked here.
      if (!filter_.accepts(frame)) continue;
      out = frame;
      ++counters_.rx;
      return RxStatus::kFrame;
    }
  }

  CanCounters counters() const override {
    CanCounters c = counters_;
    c.dropped += kernel_drops_;
    return c;
  }

  // One CAN_RAW_FILTER entry. Extended and remote frames match a non-zero mask
  // only with their flag bits clear, i.e. never; mask 0 is the kernel's
  // accept-all default. Error frames come through CAN_RAW_ERR_FILTER instead.
  bool set_filter(std::uint32_t id, std::uint32_t mask) override {
    const CanFilter f{id, mask};
    if (!f.valid()) return false;
    can_filter k{};
    k.can_id = f.id;
    k.can_mask = f.mask == 0 ? 0 : (f.mask | CAN_EFF_FLAG | CAN_RTR_FLAG);
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, &k, sizeof k) != 0) {
      ++counters_.errors;
      return false;
    }
    filter_ = f;
    return true;
  }

  std::unique_ptr<LinuxCanBus> open_peer(std::string& error) override { return open_socketcan(iface_, error); }
  const std::string& spec() const override { return spec_; }

 private:
  // SO_RXQ_OVFL: the kernel's count of frames dropped because our queue was full.
  void read_overflow(msghdr& msg) {
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
        std::memcpy(&kernel_drops_, CMSG_DATA(c), sizeof kernel_drops_);
      }
    }
  }

  int fd_;
  std::string iface_;
  std::string spec_;
  CanFilter filter_{};
  CanCounters counters_{};
  std::uint32_t kernel_drops_ = 0;
};

}  // namespace

std::unique_ptr<LinuxCanBus> open_socketcan(const std::string& iface, std::string& error) {
  if (iface.empty() || iface.size() >= IFNAMSIZ) {
    error = "socketcan: bad interface name '" + iface + "' (expected socketcan:vcan0, socketcan:can0, ...)";
    return nullptr;
  }
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    if (errno == EAFNOSUPPORT) {
      error = "socketcan: this kernel has no CAN support (socket(PF_CAN): " + std::string(std::strerror(errno)) +
              "); load it with 'sudo modprobe can-raw', or use --bus unix:/path/bus.sock";
    } else {
      error = "socketcan: socket(PF_CAN) failed: " + std::string(std::strerror(errno));
    }
    return nullptr;
  }
  const unsigned index = if_nametoindex(iface.c_str());
  if (index == 0) {
    error = "socketcan: no interface '" + iface + "'";
    if (iface == "vcan0")
      error += "; create it with: " + std::string(kCreateVcan);
    else
      error += " (a virtual one is created by: " + std::string(kCreateVcan) + ")";
    ::close(fd);
    return nullptr;
  }
  // The kernel's default CAN_RAW_FILTER accepts every frame: the open filter.
  const can_err_mask_t err_mask = CAN_ERR_MASK;
  const int one = 1;
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) != 0 ||
      ::setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one) != 0) {
    error = "socketcan: setsockopt on '" + iface + "' failed: " + std::strerror(errno);
    ::close(fd);
    return nullptr;
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(index);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    error = "socketcan: bind to '" + iface + "' failed: " + std::strerror(errno);
    if (errno == ENETDOWN) error += " (bring it up: sudo ip link set up " + iface + ")";
    ::close(fd);
    return nullptr;
  }
  return std::make_unique<SocketCanBus>(fd, iface);
}

}  // namespace arcpilot::hal::host
