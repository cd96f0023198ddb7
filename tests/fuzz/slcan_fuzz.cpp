// The SLCAN codec and adapter side (hal/slcan) fed arbitrary bytes: the first
// byte picks the Device's boot state (bit 0: open at boot), the rest go one at a
// time into a Device and into a LineDecoder. The oracle:
// - no byte makes the Device write more than kReplyMax reply bytes (its buffer
//   is larger, to see it), and every reply is one the header documents;
// - a frame is delivered only while the channel is open and not listen-only,
//   and every frame either side yields has dlc <= 8 and a standard id <= 0x7FF
//   or the extended flag with an id <= 0x1FFFFFFF;
// - every decoded frame round-trips: encode_frame of it decodes to it again;
// - the decoder counts one line per CR and one bell per BEL;
// - afterwards "\r" and a good frame line (built from the input) are decoded to
//   that frame, and the Device delivers it (when open; after "C\rO\r" always).
#include <cstdint>
#include <cstring>
#include <string_view>

#include "arcpilot/hal/slcan/codec.hpp"
#include "arcpilot/hal/slcan/device.hpp"
#include "fuzz_check.hpp"

namespace hal = arcpilot::hal;
namespace slcan = arcpilot::hal::slcan;

namespace {

constexpr std::size_t kReplySlack = 16;  // the Device's buffer exceeds kReplyMax by this
constexpr std::uint32_t kFlags = hal::kCanIdExtendedFlag | hal::kCanIdRemoteFlag;

void check_frame(const hal::CanFrame& f) {
  FUZZ_CHECK(f.dlc <= hal::kCanMaxDlc);
  const std::uint32_t id = f.id & ~kFlags;
  if ((f.id & hal::kCanIdExtendedFlag) != 0) {
    FUZZ_CHECK(id <= slcan::kExtIdMax);
  } else {
    FUZZ_CHECK(id <= hal::kCanStdIdMask);
  }
  if ((f.id & hal::kCanIdRemoteFlag) != 0) {
    for (const std::uint8_t b : f.data) FUZZ_CHECK(b == 0);
  }
}

bool same(const hal::CanFrame& a, const hal::CanFrame& b) {
  return a.id == b.id && a.dlc == b.dlc && std::memcmp(a.data, b.data, sizeof a.data) == 0;
}

void check_round_trip(const hal::CanFrame& f) {
  char text[slcan::kFrameTextMax];
  const std::size_t n = slcan::encode_frame(f, text, sizeof text);
  FUZZ_CHECK(n > 0 && n <= slcan::kFrameTextMax && text[n - 1] == '\r');
  slcan::LineDecoder d;
  slcan::Item item;
  for (std::size_t i = 0; i + 1 < n; ++i) FUZZ_CHECK(!d.feed(static_cast<std::uint8_t>(text[i]), item));
  FUZZ_CHECK(d.feed(static_cast<std::uint8_t>(text[n - 1]), item));
  FUZZ_CHECK(item.kind == slcan::Kind::kFrame && same(item.frame, f));
}

bool is_documented_reply(std::string_view r) {
  if (r == "\r" || r == "\a" || r == "z\r" || r == "Z\r") return true;
  if (r == "V1013\r" || r == "v0001\r" || r == "NAP01\r") return true;
  return r.size() == 4 && r[0] == 'F' && r[3] == '\r';
}

struct DeviceRig {
  explicit DeviceRig(bool open_at_boot) : dev(open_at_boot) {}
  // Feeds one byte; returns whether a frame was delivered (into last).
  bool feed(std::uint8_t byte) {
    char reply[slcan::kReplyMax + kReplySlack];
    const bool deliverable = dev.open() && !dev.listen_only();
    bool ready = false;
    hal::CanFrame f;
    const std::size_t n = dev.feed(byte, reply, sizeof reply, f, ready);
    FUZZ_CHECK(n <= slcan::kReplyMax);
    if (n > 0) FUZZ_CHECK(is_documented_reply(std::string_view(reply, n)));
    if (ready) {
      FUZZ_CHECK(deliverable);
      FUZZ_CHECK(n == 2 && reply[0] == (((f.id & hal::kCanIdExtendedFlag) != 0) ? 'Z' : 'z'));
      check_frame(f);
      last = f;
    }
    return ready;
  }
  bool feed_text(std::string_view text) {
    bool delivered = false;
    for (const char c : text) delivered = feed(static_cast<std::uint8_t>(c));
    return delivered;
  }
  slcan::Device dev;
  hal::CanFrame last;
};

// A valid frame from the input's first bytes (whatever they are).
hal::CanFrame good_frame(const std::uint8_t* data, std::size_t size) {
  std::uint8_t b[14] = {};
  std::memcpy(b, data, size < sizeof b ? size : sizeof b);
  hal::CanFrame f;
  const bool ext = (b[0] & 0x2) != 0;
  const bool remote = (b[0] & 0x4) != 0;
  std::uint32_t id = 0;
  std::memcpy(&id, b + 1, sizeof id);
  f.id = (ext ? (id & slcan::kExtIdMax) : (id & hal::kCanStdIdMask)) | (ext ? hal::kCanIdExtendedFlag : 0u) |
         (remote ? hal::kCanIdRemoteFlag : 0u);
  f.dlc = static_cast<std::uint8_t>(b[5] % (hal::kCanMaxDlc + 1));
  if (!remote) {
    for (std::uint8_t i = 0; i < f.dlc; ++i) f.data[i] = b[6 + i];
  }
  return f;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  DeviceRig rig((data[0] & 1) != 0);
  slcan::LineDecoder dec;
  std::uint32_t crs = 0;
  std::uint32_t bels = 0;
  std::uint32_t frames = 0;
  for (std::size_t i = 1; i < size; ++i) {
    const std::uint8_t byte = data[i];
    crs += byte == slcan::kCr ? 1u : 0u;
    bels += byte == slcan::kBel ? 1u : 0u;
    (void)rig.feed(byte);
    slcan::Item item;
    if (!dec.feed(byte, item)) continue;
    FUZZ_CHECK(byte == slcan::kCr || byte == slcan::kBel);
    if (item.kind == slcan::Kind::kFrame) {
      ++frames;
      check_frame(item.frame);
      check_round_trip(item.frame);
    }
  }
  FUZZ_CHECK(dec.counters().lines == crs && dec.counters().bells == bels && dec.counters().frames == frames);
  FUZZ_CHECK(rig.dev.decoder_counters().lines == crs);

  // Recovery: CR, then a good line.
  const hal::CanFrame want = good_frame(data, size);
  char text[slcan::kFrameTextMax];
  const std::size_t n = slcan::encode_frame(want, text, sizeof text);
  FUZZ_CHECK(n > 0);
  const std::string_view line(text, n);
  slcan::Item item;
  FUZZ_CHECK(dec.feed(slcan::kCr, item));
  bool got = false;
  for (const char c : line) got = dec.feed(static_cast<std::uint8_t>(c), item);
  FUZZ_CHECK(got && item.kind == slcan::Kind::kFrame && same(item.frame, want));

  (void)rig.feed(slcan::kCr);  // may complete a pending command line
  const bool deliverable = rig.dev.open() && !rig.dev.listen_only();
  const bool delivered = rig.feed_text(line);
  FUZZ_CHECK(delivered == deliverable);
  if (delivered) FUZZ_CHECK(same(rig.last, want));
  FUZZ_CHECK(rig.feed_text("C\rO\r") == false);
  FUZZ_CHECK(rig.dev.open() && !rig.dev.listen_only());
  FUZZ_CHECK(rig.feed_text(line) && same(rig.last, want));
  return 0;
}
