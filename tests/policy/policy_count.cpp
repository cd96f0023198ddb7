// Runs Policy::act (or the arcpilot-bench Eigen reference) N times on the
// benchmark's blob and windows, for instruction counts that machine load does
// not change. Not a test: run it twice under callgrind and difference, e.g.
//   valgrind --tool=callgrind build/<dir>/bin/policy_count fixed 1000
//   valgrind --tool=callgrind build/<dir>/bin/policy_count fixed 3000
// -> (Ir(3000) - Ir(1000)) / 2000 instructions per call.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "arcpilot/fw/policy.hpp"
#include "arcpilot/tools/blob_tools.hpp"
#include "eigen_reference.hpp"

int main(int argc, char** argv) {
  using namespace arcpilot;
  const char* what = argc > 1 ? argv[1] : "";
  const long n = argc > 2 ? std::atol(argv[2]) : 0;
  const bool fixed = std::strcmp(what, "fixed") == 0, eigen = std::strcmp(what, "eigen") == 0;
  if ((!fixed && !eigen && std::strcmp(what, "f32") != 0) || n <= 0) {
    std::fprintf(stderr, "usage: policy_count f32|fixed|eigen CALLS\n");
    return 2;
  }
  const auto blob =
      tools::make_random_blob(1, fixed ? fw::NumberType::kFixed : fw::NumberType::kF32, arch::Algorithm::kArc);
  const auto windows = tools::random_windows(99, 256);  // as arcpilot-bench
  auto policy = std::make_unique<fw::Policy>();
  const auto reference = bench::EigenReference::from_blob(blob);
  if (policy->load(blob) != fw::BlobError::kOk || (eigen && reference == nullptr)) {
    std::fprintf(stderr, "policy_count: blob rejected\n");
    return 1;
  }
  double sum = 0;
  for (long k = 0; k < n; ++k) {
    const auto& w = windows[static_cast<std::size_t>(k) % windows.size()];
    sum += eigen ? reference->act(w) : policy->act(w);
  }
  std::printf("%s: %ld calls, sum of a_n %.9g\n", what, n, sum);
  return 0;
}
