// Design: the first participant to open PATH binds it and becomes the hub; later
// ones connect to it (SOCK_STREAM, 16-byte struct can_frame records). The hub
// relays every record it reads from one client to all other clients and keeps a
// copy for its own participant; what the hub's participant sends goes to all
// clients. No echo to the sender. The hub relays only while its owner calls
// send() or receive() (no threads). When the hub goes away its clients see the
// hang-up and elect a new hub among themselves; a socket file whose owner died
// (connect: ECONNREFUSED) is removed. Election runs under flock(PATH.lock).
// Only the process that bound the path removes it: a forked copy of a hub
// shares the listening socket but not the path, and a freed inode number can
// come back for the next hub's file, so the inode alone proves nothing.
#include "unix_bus.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include "arcpilot/hal/linux/can_frame_linux.hpp"
#include "frame_ring.hpp"
#include "poll_util.hpp"

namespace arcpilot::hal::host {
namespace {

constexpr std::size_t kRecord = sizeof(struct can_frame);
constexpr std::size_t kLocalQueueDepth = 4096;
constexpr std::uint64_t kSendWaitUs = 100000;  // a client waits this long for socket space
constexpr int kElectionTries = 8;

struct Conn {
  int fd = -1;
  std::uint8_t rx[kRecord] = {};
  std::size_t have = 0;
};

std::string errno_text() { return std::strerror(errno); }

// Writes one whole record; waits up to wait_us for space. False: not written
// (*broken set when the connection must be dropped).
bool write_record(int fd, const struct can_frame& rec, std::uint64_t wait_us, bool* broken) {
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(&rec);
  std::size_t done = 0;
  const std::uint64_t deadline = detail::mono_us() + wait_us;
  while (done < kRecord) {
    const ssize_t n = ::send(fd, bytes + done, kRecord - done, MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno == EAGAIN) {
      // A half-written record would desynchronise the stream: finish it or drop the link.
      const std::uint64_t until = done == 0 ? deadline : detail::mono_us() + kSendWaitUs;
      pollfd p{fd, POLLOUT, 0};
      const int r = detail::poll_until(&p, 1, until);
      if (r > 0 || (r < 0 && errno == EINTR)) continue;
      if (done != 0) *broken = true;
      return false;
    }
    *broken = true;  // EPIPE, ECONNRESET, ...
    return false;
  }
  return true;
}

class UnixBus final : public LinuxCanBus {
 public:
  explicit UnixBus(std::string path) : path_(std::move(path)), spec_("unix:" + path_) {}
  ~UnixBus() override { detach(); }

  bool attach(std::string& error);
  bool is_hub() const { return listen_fd_ >= 0; }

  bool send(const CanFrame& frame) override {
    struct can_frame rec {};
    if (!to_linux(frame, rec)) {
      ++counters_.dropped;
      return false;
    }
    for (int attempt = 0; attempt < 2; ++attempt) {
      if (is_hub()) {
        pump();
        broadcast(rec, -1);
        ++counters_.tx;
        return true;
      }
      if (conn_.fd < 0 && !reattach()) break;
      bool broken = false;
      if (write_record(conn_.fd, rec, kSendWaitUs, &broken)) {
        ++counters_.tx;
        return true;
      }
      if (!broken) break;  // hub alive but not reading
      if (!reattach()) break;
    }
    ++counters_.dropped;
    return false;
  }

  RxStatus receive(CanFrame& out, std::uint32_t timeout_us) override {
    const std::uint64_t deadline = detail::mono_us() + timeout_us;
    for (;;) {
      if (is_hub()) pump();
      if (local_.pop(out)) {
        ++counters_.rx;
        return RxStatus::kFrame;
      }
      if (!is_hub() && conn_.fd < 0 && !reattach()) return RxStatus::kError;
      // Reused: it grows only when a client joins, never per call.
      pollfds_.clear();
      if (is_hub()) {
        pollfds_.push_back({listen_fd_, POLLIN, 0});
        for (const Conn& c : peers_) pollfds_.push_back({c.fd, POLLIN, 0});
      } else {
        pollfds_.push_back({conn_.fd, POLLIN, 0});
      }
      const int r = detail::poll_until(pollfds_.data(), pollfds_.size(), deadline);
      if (r == 0 || (r < 0 && errno == EINTR)) return RxStatus::kTimeout;
      if (r < 0) {
        ++counters_.errors;
        return RxStatus::kError;
      }
      if (!is_hub()) {
        bool closed = false;
        read_conn(conn_, -1, &closed);
        if (closed) {
          // The hub went away: frames in flight are lost, as on a bus reset.
          ++counters_.errors;
          if (!reattach()) return RxStatus::kError;
        }
      }
    }
  }

  CanCounters counters() const override { return counters_; }

  // Our own participant's filter; the hub relays every record whatever it is.
  bool set_filter(std::uint32_t id, std::uint32_t mask) override { return local_.set_filter(id, mask); }

  std::unique_ptr<LinuxCanBus> open_peer(std::string& error) override { return open_unix_bus(path_, error); }
  const std::string& spec() const override { return spec_; }

 private:
  void detach();
  bool reattach() {
    detach();
    std::string error;
    if (attach(error)) return true;
    ++counters_.errors;
    return false;
  }

  // Hub: accept newcomers and move every complete record read from a client on.
  void pump() {
    for (;;) {
      const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (fd < 0) break;
      Conn c;
      c.fd = fd;
      peers_.push_back(c);
    }
    for (std::size_t i = 0; i < peers_.size(); ++i) {
      bool closed = false;
      read_conn(peers_[i], static_cast<int>(i), &closed);
      if (closed) drop_peer(i);
    }
    compact();
  }

  // Reads what is available on one connection; each whole record is relayed to
  // the other peers (hub, `from` >= 0) and queued for our own participant.
  void read_conn(Conn& c, int from, bool* closed) {
    for (;;) {
      const ssize_t n = ::recv(c.fd, c.rx + c.have, kRecord - c.have, MSG_DONTWAIT);
      if (n == 0) {
        *closed = true;
        return;
      }
      if (n < 0) {
        if (errno == EINTR) continue;
        if (errno != EAGAIN) *closed = true;
        return;
      }
      c.have += static_cast<std::size_t>(n);
      if (c.have < kRecord) continue;
      c.have = 0;
      struct can_frame rec {};
      std::memcpy(&rec, c.rx, kRecord);
      if (from >= 0) broadcast(rec, from);
      take(rec);
    }
  }

  void take(const struct can_frame& rec) {
    CanFrame frame;
    if (from_linux(rec, frame) == LinuxFrameKind::kError) {
      ++counters_.errors;
      return;
    }
    if (local_.push(frame) == decltype(local_)::Push::kFull) ++counters_.dropped;
  }

  // Hub: to every client except `except`, never waiting for a slow one.
  void broadcast(const struct can_frame& rec, int except) {
    for (std::size_t i = 0; i < peers_.size(); ++i) {
      if (static_cast<int>(i) == except || peers_[i].fd < 0) continue;
      bool broken = false;
      if (!write_record(peers_[i].fd, rec, 0, &broken)) {
        ++counters_.dropped;
        if (broken) drop_peer(i);
      }
    }
  }

  void drop_peer(std::size_t i) {
    if (peers_[i].fd >= 0) ::close(peers_[i].fd);
    peers_[i].fd = -1;
  }
  void compact() {
    std::erase_if(peers_, [](const Conn& c) { return c.fd < 0; });
  }

  std::string path_;
  std::string spec_;
  int listen_fd_ = -1;  // hub only
  ino_t hub_inode_ = 0;
  dev_t hub_dev_ = 0;
  pid_t hub_pid_ = 0;
  std::vector<Conn> peers_;  // hub only
  Conn conn_;                // client only: the link to the hub
  std::vector<pollfd> pollfds_;
  detail::FrameRing<kLocalQueueDepth> local_;
  CanCounters counters_{};
};

void UnixBus::detach() {
  if (conn_.fd >= 0) ::close(conn_.fd);
  conn_ = Conn{};
  for (Conn& c : peers_) {
    if (c.fd >= 0) ::close(c.fd);
  }
  peers_.clear();
  if (listen_fd_ >= 0) {
    // Remove the socket file only if it is still ours (a new hub may own the path).
    struct stat st {};
    if (::getpid() == hub_pid_ && ::stat(path_.c_str(), &st) == 0 && st.st_ino == hub_inode_ && st.st_dev == hub_dev_) {
      ::unlink(path_.c_str());
    }
    ::close(listen_fd_);
    listen_fd_ = -1;
  }
}

bool UnixBus::attach(std::string& error) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (path_.empty() || path_.size() >= sizeof addr.sun_path) {
    error =
        "unix bus: socket path must be 1.." + std::to_string(sizeof addr.sun_path - 1) + " characters: '" + path_ + "'";
    return false;
  }
  std::memcpy(addr.sun_path, path_.c_str(), path_.size() + 1);
  const auto* sa = reinterpret_cast<const sockaddr*>(&addr);

  const std::string lock_path = path_ + ".lock";
  const int lock_fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (lock_fd < 0) {
    error = "unix bus: cannot create lock file '" + lock_path + "': " + errno_text();
    return false;
  }
  while (::flock(lock_fd, LOCK_EX) != 0 && errno == EINTR) {
  }
  bool ok = false;
  for (int attempt = 0; attempt < kElectionTries && !ok; ++attempt) {
    const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) {
      error = "unix bus: socket() failed: " + errno_text();
      break;
    }
    if (::connect(fd, sa, sizeof addr) == 0) {
      ::fcntl(fd, F_SETFL, O_NONBLOCK);
      conn_.fd = fd;
      ok = true;
      break;
    }
    const int connect_errno = errno;
    if (connect_errno != ENOENT && connect_errno != ECONNREFUSED) {
      error = "unix bus: cannot connect to '" + path_ + "': " + std::strerror(connect_errno);
      ::close(fd);
      break;
    }
    // Nobody listens: a missing path, or a stale file left by a hub that died.
    if (connect_errno == ECONNREFUSED) ::unlink(path_.c_str());
    if (::bind(fd, sa, sizeof addr) == 0 && ::listen(fd, 64) == 0) {
      ::fcntl(fd, F_SETFL, O_NONBLOCK);
      struct stat st {};
      if (::stat(path_.c_str(), &st) == 0) {
        hub_inode_ = st.st_ino;
        hub_dev_ = st.st_dev;
      }
      hub_pid_ = ::getpid();
      listen_fd_ = fd;
      ok = true;
      break;
    }
    const int bind_errno = errno;
    ::close(fd);
    if (bind_errno != EADDRINUSE) {
      error = "unix bus: cannot bind '" + path_ + "': " + std::strerror(bind_errno);
      break;
    }
    error = "unix bus: '" + path_ + "' is in use but does not accept connections";
  }
  ::flock(lock_fd, LOCK_UN);
  ::close(lock_fd);
  return ok;
}

}  // namespace

std::unique_ptr<LinuxCanBus> open_unix_bus(const std::string& path, std::string& error) {
  auto bus = std::make_unique<UnixBus>(path);
  if (!bus->attach(error)) return nullptr;
  return bus;
}

}  // namespace arcpilot::hal::host
