#include "arcpilot/tools/blob_tools.hpp"

#include <bit>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "arcpilot/fw/byte_order.hpp"
#include "arcpilot/fw/crc32.hpp"
#include "arcpilot/fw/fixed_point.hpp"
#include "arcpilot/tools/error.hpp"
#include "arcpilot/tools/files.hpp"
#include "arcpilot/tools/rng.hpp"

namespace arcpilot::tools {

static_assert(__STDCPP_DEFAULT_NEW_ALIGNMENT__ >= fw::blob::kAlign, "vector<uint8_t> must give 16-byte aligned blobs");

namespace {

std::array<std::uint8_t, fw::blob::kTagSize> make_tag(const std::string& s) {
  std::array<std::uint8_t, fw::blob::kTagSize> t{};
  for (std::size_t i = 0; i < s.size() && i < t.size(); ++i) t[i] = static_cast<std::uint8_t>(s[i]);
  return t;
}

}  // namespace

Bytes make_f32_blob(arch::Algorithm algorithm, const F32Tensors& tensors, const fw::FlightParams& params,
                    const Provenance& provenance) {
  fw::BlobContents c;
  c.number_type = fw::NumberType::kF32;
  c.algorithm = algorithm;
  c.params = params;
  c.seed = provenance.seed;
  c.episodes = provenance.episodes;
  c.tag = make_tag(provenance.tag);
  for (std::size_t i = 0; i < arch::kTensorCount; ++i) c.f32[i] = tensors[i];
  Bytes out(fw::blob::blob_size(c.number_type, algorithm));
  const auto r = fw::write_blob(c, out);
  if (r.error != fw::BlobError::kOk) throw Error(fw::blob_error_message(r.error));
  return out;
}

F32Tensors random_tensors(arch::Algorithm algorithm, std::uint64_t seed) {
  tools::Rng rng(seed);
  F32Tensors t;
  const auto shapes = arch::tensor_shapes(algorithm);
  for (std::size_t i = 0; i < arch::kTensorCount; ++i) {
    const auto& s = shapes[i];
    t[i].resize(s.size());
    const bool bias = s.cols == 1;
    const double limit = bias ? 0.1 : std::sqrt(6.0 / (static_cast<double>(s.cols) + static_cast<double>(s.rows)));
    for (auto& v : t[i]) v = static_cast<float>(rng.uniform(-limit, limit));
  }
  auto& lstm_b = t[static_cast<std::size_t>(arch::Tensor::kLstmB)];
  for (std::size_t j = arch::kLstmUnits; j < 2 * arch::kLstmUnits && j < lstm_b.size(); ++j) lstm_b[j] += 1.0f;
  return t;
}

Bytes make_random_blob(std::uint64_t seed, fw::NumberType type, arch::Algorithm algorithm) {
  const Provenance prov{seed, 0, "random seed=" + std::to_string(seed)};
  Bytes f32 = make_f32_blob(algorithm, random_tensors(algorithm, seed), fw::FlightParams{}, prov);
  if (type == fw::NumberType::kF32) return f32;
  QuantizeOptions opt;
  opt.random_seed = seed;
  auto q = quantize_blob(f32, {}, opt);
  if (q.error != fw::BlobError::kOk) throw Error(fw::blob_error_message(q.error));
  return q.blob;
}

std::vector<fw::ObsWindow> random_windows(std::uint64_t seed, std::size_t count) {
  tools::Rng rng(seed);
  std::vector<fw::ObsWindow> w(count);
  for (auto& win : w) {
    for (auto& o : win) {
      for (auto& v : o) v = static_cast<float>(rng.uniform());
    }
  }
  return w;
}

int frac_bits_for(double max_abs) {
  int q = fw::kMaxFracBits;
  while (q > 0 && max_abs * std::ldexp(1.0, q) > 32767.0) --q;
  return q;
}

ShieldParamsResult set_shield_params(std::span<const std::uint8_t> blob, const fw::FlightParams& p) {
  using namespace fw::blob;
  fw::BlobInfo info;
  if (const auto e = fw::parse_blob(blob, info); e != fw::BlobError::kOk) return {e, {}};
  fw::FlightParams all = info.params;
  all.shield_chord_clear_m = p.shield_chord_clear_m;
  all.shield_orbit_clear_m = p.shield_orbit_clear_m;
  all.shield_lookahead_ticks = p.shield_lookahead_ticks;
  all.shield_hold_steps = p.shield_hold_steps;
  if (const auto e = fw::check_params(all); e != fw::BlobError::kOk) return {e, {}};
  Bytes out(blob.begin(), blob.begin() + info.total_size);
  fw::put_u16(out, kOffVersion, kFormatVersion);
  fw::put_u32(out, kOffLayoutHash, layout_hash(info.number_type, info.algorithm, kFormatVersion));
  fw::put_u32(out, kOffShieldChord, std::bit_cast<std::uint32_t>(all.shield_chord_clear_m));
  fw::put_u32(out, kOffShieldOrbit, std::bit_cast<std::uint32_t>(all.shield_orbit_clear_m));
  fw::put_u16(out, kOffShieldLookahead, all.shield_lookahead_ticks);
  fw::put_u16(out, kOffShieldHold, all.shield_hold_steps);
  fw::Crc32 crc;
  crc.update(std::span<const std::uint8_t>(out).first(kOffCrc));
  crc.update(std::span<const std::uint8_t>(out).subspan(kOffCrc + 4));
  fw::put_u32(out, kOffCrc, crc.value());
  fw::BlobInfo check;
  if (const auto e = fw::parse_blob(out, check); e != fw::BlobError::kOk) return {e, {}};
  return {fw::BlobError::kOk, std::move(out)};
}

QuantizeResult quantize_blob(std::span<const std::uint8_t> f32_blob, std::span<const fw::ObsWindow> calibration,
                             const QuantizeOptions& options) {
  QuantizeResult res;
  fw::BlobInfo info;
  res.error = fw::parse_blob(f32_blob, info);
  if (res.error != fw::BlobError::kOk) return res;
  if (info.number_type != fw::NumberType::kF32) {
    res.error = fw::BlobError::kBadNumberType;
    return res;
  }
  // Activation ranges on the float path.
  fw::nn::PolicyNet<fw::nn::F32> net;
  net.bind(info, f32_blob);
  fw::nn::Scratch<fw::nn::F32> scratch{};
  for (const auto& w : calibration) net.forward(w, scratch, &res.ranges);
  for (const auto& w : random_windows(options.random_seed, options.random_windows))
    net.forward(w, scratch, &res.ranges);

  const bool arc = info.algorithm == arch::Algorithm::kArc;
  const auto shapes = arch::tensor_shapes(info.algorithm);
  std::array<std::vector<std::int16_t>, arch::kTensorCount> fixed;
  for (std::size_t i = 0; i < arch::kTensorCount; ++i) {
    if (shapes[i].size() == 0) continue;
    const auto* p = reinterpret_cast<const float*>(f32_blob.data() + info.tensors[i].offset);
    double m = 0;
    for (std::size_t k = 0; k < info.tensors[i].count; ++k) m = std::fmax(m, std::fabs(double{p[k]}));
    const int q = frac_bits_for(m);
    res.q.weight[i] = static_cast<std::int8_t>(q);
    fixed[i].resize(info.tensors[i].count);
    for (std::size_t k = 0; k < fixed[i].size(); ++k) fixed[i][k] = fw::fx::from_float(p[k], q);
  }
  for (std::size_t i = 0; i < fw::kActPointCount; ++i) {
    const auto pt = static_cast<fw::ActPoint>(i);
    const bool lstm_point = pt == fw::ActPoint::kGatePre || pt == fw::ActPoint::kCell || pt == fw::ActPoint::kHidden;
    if (!arc && lstm_point) continue;
    double bound = double{res.ranges.max_abs[i]} * options.headroom;
    if (pt == fw::ActPoint::kInput) bound = 1.0;   // normalised observations
    if (pt == fw::ActPoint::kHidden) bound = 0.0;  // |o * tanh(c)| < 1: Q15
    res.q.act[i] = static_cast<std::int8_t>(frac_bits_for(bound));
  }

  fw::BlobContents c;
  c.number_type = fw::NumberType::kFixed;
  c.algorithm = info.algorithm;
  c.params = info.params;
  c.seed = info.seed;
  c.episodes = info.episodes;
  c.tag = info.tag;
  c.q = res.q;
  for (std::size_t i = 0; i < arch::kTensorCount; ++i) c.fixed[i] = fixed[i];
  res.blob.resize(fw::blob::blob_size(c.number_type, c.algorithm));
  const auto w = fw::write_blob(c, res.blob);
  res.error = w.error;
  if (w.error != fw::BlobError::kOk) res.blob.clear();
  return res;
}

Bytes read_blob_file(const std::string& path) { return read_input_file(path, "weight blob", kMaxBlobFileBytes); }

void write_file(const std::string& path, std::span<const std::uint8_t> bytes) { write_file_atomically(path, bytes); }

std::vector<fw::ObsWindow> read_calibration_file(const std::string& path) {
  std::istringstream f(read_input_text(path, "calibration file", kMaxCalibrationFileBytes));
  std::vector<fw::ObsWindow> out;
  std::string line;
  std::size_t lineno = 0;
  constexpr std::size_t kValues = arch::kWindow * arch::kObsDim;
  while (std::getline(f, line)) {
    ++lineno;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[line.find_first_not_of(" \t\r")] == '#') continue;
    for (auto& ch : line) {
      if (ch == ',') ch = ' ';
    }
    std::istringstream in(line);
    std::vector<double> v;
    std::string tok;
    while (in >> tok) {
      std::size_t used = 0;
      double d = 0;
      try {
        d = std::stod(tok, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != tok.size() || !std::isfinite(d)) {
        throw Error(path + ":" + std::to_string(lineno) + ": not a finite number: '" + tok + "'");
      }
      v.push_back(d);
    }
    if (v.size() != kValues) {
      throw Error(path + ":" + std::to_string(lineno) + ": expected " + std::to_string(kValues) + " values, got " +
                  std::to_string(v.size()));
    }
    fw::ObsWindow w{};
    for (std::size_t k = 0; k < kValues; ++k) w[k / arch::kObsDim][k % arch::kObsDim] = static_cast<float>(v[k]);
    out.push_back(w);
  }
  return out;
}

}  // namespace arcpilot::tools
