#include "loopback.hpp"

#include <algorithm>
#include <vector>

#include "frame_ring.hpp"

namespace arcpilot::hal::host {
namespace {

// Frames one endpoint may hold unread before new ones are dropped (a CAN
// controller's receive FIFO overflowing).
constexpr std::size_t kQueueDepth = 4096;

class LoopbackEndpoint;

struct LoopbackMedium {
  std::vector<LoopbackEndpoint*> endpoints;
};

// Only opening and closing an endpoint allocate; send and receive never do.
class LoopbackEndpoint final : public LinuxCanBus {
 public:
  explicit LoopbackEndpoint(std::shared_ptr<LoopbackMedium> medium) : medium_(std::move(medium)) {
    medium_->endpoints.push_back(this);
  }
  ~LoopbackEndpoint() override {
    auto& eps = medium_->endpoints;
    eps.erase(std::remove(eps.begin(), eps.end(), this), eps.end());
  }

  bool send(const CanFrame& frame) override {
    if (frame.dlc > kCanMaxDlc) {
      ++counters_.dropped;
      return false;
    }
    ++counters_.tx;
    for (LoopbackEndpoint* ep : medium_->endpoints) {
      if (ep != this) ep->deliver(frame);
    }
    return true;
  }

  // Nothing can arrive while this thread waits, so the timeout is not slept:
  // the in-process SIL stays deterministic and runs as fast as it can.
  RxStatus receive(CanFrame& out, std::uint32_t /*timeout_us*/) override {
    if (!queue_.pop(out)) return RxStatus::kTimeout;
    ++counters_.rx;
    return RxStatus::kFrame;
  }

  CanCounters counters() const override { return counters_; }

  bool set_filter(std::uint32_t id, std::uint32_t mask) override { return queue_.set_filter(id, mask); }

  std::unique_ptr<LinuxCanBus> open_peer(std::string& /*error*/) override {
    return std::make_unique<LoopbackEndpoint>(medium_);
  }
  const std::string& spec() const override { return spec_; }

 private:
  // Filtered on arrival, like a controller's filter bank: other nodes' traffic
  // never fills this endpoint's queue.
  void deliver(const CanFrame& frame) {
    if (queue_.push(frame) == decltype(queue_)::Push::kFull) ++counters_.dropped;
  }

  std::shared_ptr<LoopbackMedium> medium_;
  detail::FrameRing<kQueueDepth> queue_;
  CanCounters counters_{};
  std::string spec_ = "loopback";
};

}  // namespace

std::unique_ptr<LinuxCanBus> open_loopback() {
  return std::make_unique<LoopbackEndpoint>(std::make_shared<LoopbackMedium>());
}

}  // namespace arcpilot::hal::host
