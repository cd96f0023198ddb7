// Weight blob reader and heap-free writer (format v2; the reader also takes v1;
// blob_format.hpp, docs/BLOB_FORMAT.md). The reader makes every check and copies nothing.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "arcpilot/fw/arch.hpp"
#include "arcpilot/fw/blob_format.hpp"
#include "arcpilot/fw/flight_params.hpp"

namespace arcpilot::fw {

// Checked in this order; the first failing check is reported.
enum class [[nodiscard]] BlobError : std::uint8_t{
    kOk = 0,
    kTooSmall,            // fewer bytes than a v1 header
    kBadMagic,            // not "APWB"
    kBadVersion,          // format version is neither 1 nor 2
    kBadHeaderSize,       // header size field is not 256
    kBadNumberType,       // number type neither f32 (1) nor fixed (2)
    kBadAlgorithm,        // algorithm neither ARC (1) nor DDPG (2)
    kBadReserved,         // a reserved header byte is not zero
    kBadTotalSize,        // total size not a multiple of 16, beyond the limit, or not the layout's size
    kTruncated,           // fewer bytes than the total size field says
    kArchMismatch,        // descriptor dims or tensor shapes differ from the compiled-in ones
    kLayoutHashMismatch,  // layout hash differs from the compiled-in layout's
    kBadQFormat,          // a Q format outside its range, set where unused, or LSTM shifts too far apart
    kBadParams,           // a flight parameter non-finite or out of range
    kTensorSizeMismatch,  // a directory element count differs from the tensor's shape
    kTensorMisaligned,    // a tensor not at a 16-byte aligned address (offset, or the bytes' base)
    kTensorOutOfBounds,   // a tensor starts before the payload or ends past the total size
    kTensorOverlap,       // tensors out of order or overlapping
    kBadPadding,          // a padding byte between tensors is not zero
    kBadCrc,              // CRC32 over header and payload does not match
    kBufferTooSmall,      // writer: the output buffer cannot hold the blob
    kBadShieldParams,     // v2: a shield parameter non-finite or out of range (checked after kBadParams)
    kCount};

// Specific, human readable; never null.
const char* blob_error_message(BlobError e);
// Short stable name ("bad_crc", ...), for logs and JSON.
const char* blob_error_name(BlobError e);

struct TensorRef {
  std::uint32_t offset = 0;  // from the blob start
  std::uint32_t count = 0;   // elements
};

struct BlobInfo {
  std::uint16_t format_version = 0;
  NumberType number_type = NumberType::kF32;
  arch::Algorithm algorithm = arch::Algorithm::kArc;
  std::uint32_t total_size = 0;
  std::uint32_t crc32 = 0;
  std::uint32_t layout_hash = 0;
  std::uint64_t seed = 0;
  std::uint32_t episodes = 0;
  std::array<std::uint8_t, blob::kTagSize> tag{};
  FlightParams params{};
  std::size_t policy_params = 0;  // trainable parameters of the stored policy
  QFormats q{};                   // all zero for f32 blobs
  std::array<TensorRef, arch::kTensorCount> tensors{};
};

// All checks, in BlobError order. `bytes` may extend past the blob (a flash
// partition); only total_size bytes are read. The bytes must start at a 16-byte
// aligned address (tensors are used in place), else kTensorMisaligned.
BlobError parse_blob(std::span<const std::uint8_t> bytes, BlobInfo& out);

// What a writer puts in a blob. Tensor spans must have exactly the element
// count of arch::tensor_shapes(algorithm) (empty for DDPG's LSTM tensors); the
// span set matching number_type is used, the other is ignored.
struct BlobContents {
  NumberType number_type = NumberType::kF32;
  arch::Algorithm algorithm = arch::Algorithm::kArc;
  FlightParams params{};
  std::uint64_t seed = 0;
  std::uint32_t episodes = 0;
  std::array<std::uint8_t, blob::kTagSize> tag{};
  QFormats q{};
  std::array<std::span<const float>, arch::kTensorCount> f32{};
  std::array<std::span<const std::int16_t>, arch::kTensorCount> fixed{};
};

struct WriteResult {
  BlobError error = BlobError::kOk;
  std::size_t size = 0;  // bytes written when error == kOk
};

// Serialises `c` into `out` (no heap). Checks the contents with the reader's
// rules first (kArchMismatch → kTensorSizeMismatch, kBadQFormat, kBadParams) and
// returns kBufferTooSmall if out.size() < blob::blob_size(...).
WriteResult write_blob(const BlobContents& c, std::span<std::uint8_t> out);

// Checks shared by the reader and the writer.
BlobError check_q_formats(NumberType t, arch::Algorithm a, const QFormats& q);
BlobError check_params(const FlightParams& p);

}  // namespace arcpilot::fw
