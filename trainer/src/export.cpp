#include "arcpilot/trainer/export.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>

#include "arcpilot/fw/blob.hpp"
#include "arcpilot/tools/error.hpp"
#include "arcpilot/tools/files.hpp"

namespace arcpilot::trainer {

namespace {

void put(std::vector<float>& dst, const Eigen::Map<const Mat<float>>& m) {
  // Row-major [rows][cols] from the col-major training layout.
  dst.resize(static_cast<std::size_t>(m.size()));
  std::size_t k = 0;
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) dst[k++] = m(i, j);
}
void put(std::vector<float>& dst, const Eigen::Map<const Vec<float>>& v) { dst.assign(v.data(), v.data() + v.size()); }

}  // namespace

PolicyTensors policy_tensors(const Agent<float>& agent) {
  PolicyTensors t;
  const float* p = agent.params().data();
  using T = arch::Tensor;
  auto at = [&t](T k) -> std::vector<float>& { return t[static_cast<std::size_t>(k)]; };
  if (agent.recurrent()) {
    put(at(T::kLstmWx), agent.lstm().Wx(p));
    put(at(T::kLstmWh), agent.lstm().Wh(p));
    put(at(T::kLstmB), agent.lstm().b(p));
  }
  put(at(T::kDense1W), agent.actor_layer(0).W(p));
  put(at(T::kDense1B), agent.actor_layer(0).b(p));
  put(at(T::kDense2W), agent.actor_layer(1).W(p));
  put(at(T::kDense2B), agent.actor_layer(1).b(p));
  put(at(T::kDense3W), agent.actor_layer(2).W(p));
  put(at(T::kDense3B), agent.actor_layer(2).b(p));
  return t;
}

std::vector<std::uint8_t> export_f32_blob(const Agent<float>& agent, const Provenance& prov) {
  const PolicyTensors t = policy_tensors(agent);
  fw::BlobContents c;
  c.number_type = fw::NumberType::kF32;
  c.algorithm = agent.recurrent() ? arch::Algorithm::kArc : arch::Algorithm::kDdpg;
  c.seed = prov.seed;
  c.episodes = prov.episodes;
  std::copy_n(prov.tag.begin(), std::min(prov.tag.size(), c.tag.size()), c.tag.begin());
  for (std::size_t i = 0; i < arch::kTensorCount; ++i) c.f32[i] = std::span<const float>(t[i]);
  std::vector<std::uint8_t> out(fw::blob::blob_size(c.number_type, c.algorithm));
  const fw::WriteResult r = fw::write_blob(c, out);
  if (r.error != fw::BlobError::kOk) {
    throw tools::Error(std::string("blob export failed: ") + fw::blob_error_message(r.error));
  }
  out.resize(r.size);
  return out;
}

void write_file_atomic(const std::filesystem::path& path, std::span<const std::uint8_t> bytes) {
  tools::write_file_atomically(path, bytes);
}

void write_file_atomic(const std::filesystem::path& path, const std::string& text) {
  tools::write_file_atomically(path, text);
}

}  // namespace arcpilot::trainer
