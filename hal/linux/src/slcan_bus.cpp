// Design: one file descriptor (a raw tty or a connected Unix stream socket),
// non-blocking. send() writes one encoded frame line; receive() reads what the
// line holds, feeds the bytes to a LineDecoder and queues the frames behind the
// acceptance filter. Acks (z, Z, bare CR) are counted, never delivered; a BEL is
// counted as an error; any other line is garbage, counted as dropped. A line
// half-written when the peer stopped reading is ended with a CR before the next
// one, so the peer throws that one away (and answers BEL) instead of merging
// two. A peer that hangs up (EOF, EIO, EPIPE, ECONNRESET, POLLHUP) makes every
// later call fail with kError / false, counted.
#include "arcpilot/hal/linux/slcan_bus.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "frame_ring.hpp"
#include "poll_util.hpp"

namespace arcpilot::hal::host {
namespace {

constexpr std::size_t kQueueDepth = 1024;
constexpr std::size_t kReadChunk = 256;
constexpr std::uint64_t kSendWaitUs = 100000;        // wait this long for line space before dropping a frame
constexpr std::uint64_t kStartReplyWaitUs = 200000;  // wait this long for the start sequence's replies
constexpr char kStartSequence[] = "\r\r\rC\rS6\rO\r";
constexpr std::uint32_t kStartReplies = 3;  // C, S6, O (the empty lines get none)

std::string errno_text(int e) { return std::strerror(e); }

class SlcanBusImpl final : public SlcanBus {
 public:
  SlcanBusImpl(int fd, bool socket, std::string path)
      : fd_(fd), socket_(socket), path_(std::move(path)), spec_("slcan:" + path_) {}
  ~SlcanBusImpl() override { ::close(fd_); }

  bool start() {
    pending_start_ = kStartReplies;
    if (!write_all(kStartSequence, sizeof kStartSequence - 1, kSendWaitUs)) return false;
    const std::uint64_t deadline = detail::mono_us() + kStartReplyWaitUs;
    while (pending_start_ > 0 && !closed_) {
      if (!wait_and_read(deadline)) break;
    }
    return !closed_;
  }

  bool send(const CanFrame& frame) override {
    char text[1 + slcan::kFrameTextMax];  // a CR that ends a broken line, then the frame
    std::size_t n = 0;
    if (broken_line_) text[n++] = static_cast<char>(slcan::kCr);
    const std::size_t len = slcan::encode_frame(frame, text + n, sizeof text - n);
    if (len == 0) {
      ++counters_.dropped;
      return false;
    }
    n += len;
    if (closed_) {
      ++counters_.errors;
      return false;
    }
    broken_line_ = false;
    if (!write_all(text, n, kSendWaitUs)) {
      if (closed_) {
        ++counters_.errors;
      } else {
        ++counters_.dropped;
      }
      return false;
    }
    ++counters_.tx;
    return true;
  }

  RxStatus receive(CanFrame& out, std::uint32_t timeout_us) override {
    const std::uint64_t deadline = detail::mono_us() + timeout_us;
    for (;;) {
      if (ring_.pop(out)) {
        ++counters_.rx;
        return RxStatus::kFrame;
      }
      if (closed_) {
        ++counters_.errors;
        return RxStatus::kError;
      }
      if (!wait_and_read(deadline)) {
        if (closed_) continue;  // report it above
        if (poll_failed_) {
          poll_failed_ = false;
          ++counters_.errors;
          return RxStatus::kError;
        }
        return RxStatus::kTimeout;
      }
    }
  }

  CanCounters counters() const override { return counters_; }
  bool set_filter(std::uint32_t id, std::uint32_t mask) override { return ring_.set_filter(id, mask); }

  std::unique_ptr<LinuxCanBus> open_peer(std::string& error) override {
    error = "slcan: a serial line has two ends, this one is taken: no second participant on '" + path_ + "'";
    return nullptr;
  }
  const std::string& spec() const override { return spec_; }

  SlcanLinkCounters link_counters() const override {
    SlcanLinkCounters c = link_;
    c.decoder = decoder_.counters();
    return c;
  }

 private:
  // Waits for input until deadline and takes what is there. False on timeout,
  // a poll failure (poll_failed_) or a hang-up (closed_).
  bool wait_and_read(std::uint64_t deadline) {
    pollfd p{fd_, POLLIN, 0};
    const int r = detail::poll_until(&p, 1, deadline);
    if (r == 0 || (r < 0 && errno == EINTR)) return false;
    if (r < 0) {
      poll_failed_ = true;
      return false;
    }
    std::uint8_t buf[kReadChunk];
    const ssize_t n = ::read(fd_, buf, sizeof buf);
    if (n > 0) {
      for (ssize_t i = 0; i < n; ++i) take(buf[i]);
      return true;
    }
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) return true;
    closed_ = true;  // EOF, or EIO from a pty whose other end closed
    return false;
  }

  void take(std::uint8_t byte) {
    slcan::Item item;
    if (!decoder_.feed(byte, item)) return;
    switch (item.kind) {
      case slcan::Kind::kFrame:
        if (ring_.push(item.frame) == decltype(ring_)::Push::kFull) ++counters_.dropped;
        return;
      case slcan::Kind::kEmpty:
      case slcan::Kind::kAck:
      case slcan::Kind::kAckExtended:
        if (item.kind == slcan::Kind::kEmpty && pending_start_ > 0) {
          --pending_start_;
          ++link_.start_replies;
          return;
        }
        ++link_.acks;
        return;
      case slcan::Kind::kBell:
        if (pending_start_ > 0) {
          --pending_start_;
          ++link_.start_replies;
          ++link_.start_refused;
          return;
        }
        ++link_.bells;
        ++counters_.errors;
        return;
      default:
        ++link_.bad_lines;
        ++counters_.dropped;
        return;
    }
  }

  // Writes n bytes, waiting up to wait_us for space. False when they could not
  // all be written (closed_ set if the peer is gone; broken_line_ if part was).
  bool write_all(const char* p, std::size_t n, std::uint64_t wait_us) {
    const std::uint64_t deadline = detail::mono_us() + wait_us;
    std::size_t done = 0;
    while (done < n) {
      const ssize_t w =
          socket_ ? ::send(fd_, p + done, n - done, MSG_DONTWAIT | MSG_NOSIGNAL) : ::write(fd_, p + done, n - done);
      if (w > 0) {
        done += static_cast<std::size_t>(w);
        continue;
      }
      if (w < 0 && errno == EINTR) continue;
      if (w < 0 && errno == EAGAIN) {
        pollfd q{fd_, POLLOUT, 0};
        const int r = detail::poll_until(&q, 1, deadline);
        if (r > 0 && (q.revents & (POLLHUP | POLLERR)) == 0) continue;
        if (r < 0 && errno == EINTR) continue;
        if (r > 0) {
          closed_ = true;
        } else if (done > 0) {
          broken_line_ = true;
        }
        return false;
      }
      closed_ = true;  // EPIPE, ECONNRESET, EIO
      return false;
    }
    return true;
  }

  int fd_;
  bool socket_;
  std::string path_;
  std::string spec_;
  bool closed_ = false;
  bool broken_line_ = false;
  bool poll_failed_ = false;
  std::uint32_t pending_start_ = 0;
  slcan::LineDecoder decoder_;
  detail::FrameRing<kQueueDepth> ring_;
  CanCounters counters_{};
  SlcanLinkCounters link_{};
};

// A raw 115200 8N1 line without flow control; reads never block.
bool make_raw(int fd, const std::string& path, std::string& error) {
  termios t{};
  if (::tcgetattr(fd, &t) != 0) {
    error = "slcan: cannot read the line settings of '" + path + "': " + errno_text(errno);
    return false;
  }
  ::cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | CRTSCTS | PARENB);
  t.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  if (::cfsetispeed(&t, B115200) != 0 || ::cfsetospeed(&t, B115200) != 0 || ::tcsetattr(fd, TCSANOW, &t) != 0) {
    error = "slcan: cannot set '" + path + "' to raw 115200 8N1: " + errno_text(errno);
    return false;
  }
  ::tcflush(fd, TCIOFLUSH);  // nothing stale from before we opened it
  return true;
}

int connect_socket(const std::string& path, std::string& error) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (path.size() >= sizeof addr.sun_path) {
    error =
        "slcan: socket path longer than " + std::to_string(sizeof addr.sun_path - 1) + " characters: '" + path + "'";
    return -1;
  }
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    error = "slcan: socket() failed: " + errno_text(errno);
    return -1;
  }
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    error = "slcan: cannot connect to the socket '" + path + "': " + errno_text(errno) +
            " (is its server, e.g. QEMU's -chardev socket,server=on, running?)";
    ::close(fd);
    return -1;
  }
  ::fcntl(fd, F_SETFL, O_NONBLOCK);
  return fd;
}

}  // namespace

std::unique_ptr<SlcanBus> open_slcan(const std::string& path, std::string& error) {
  if (path.empty()) {
    error = "slcan: missing path: expected slcan:PATH, PATH a tty/pty or a Unix stream socket";
    return nullptr;
  }
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    error = "slcan: cannot open '" + path + "': " + errno_text(errno);
    return nullptr;
  }
  int fd = -1;
  const bool socket = S_ISSOCK(st.st_mode);
  if (socket) {
    fd = connect_socket(path, error);
    if (fd < 0) return nullptr;
  } else {
    if (!S_ISCHR(st.st_mode)) {
      error = "slcan: '" + path + "' is neither a tty nor a Unix socket";
      return nullptr;
    }
    fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
      error = "slcan: cannot open '" + path + "': " + errno_text(errno);
      return nullptr;
    }
    if (::isatty(fd) == 0) {
      error = "slcan: '" + path + "' is a character device but not a tty";
      ::close(fd);
      return nullptr;
    }
    if (!make_raw(fd, path, error)) {
      ::close(fd);
      return nullptr;
    }
  }
  auto bus = std::make_unique<SlcanBusImpl>(fd, socket, path);
  if (!bus->start()) {
    error = "slcan: '" + path + "' closed while the start sequence was sent";
    return nullptr;
  }
  return bus;
}

}  // namespace arcpilot::hal::host
