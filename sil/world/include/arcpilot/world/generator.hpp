// Procedural layouts for training (SPEC §1 families) and the reachability check.
#pragma once

#include <optional>
#include <string_view>
#include <vector>

#include "arcpilot/tools/rng.hpp"
#include "arcpilot/world/layout.hpp"

namespace arcpilot::world {

using tools::Rng;

enum class Family { kNone, kSimple, kComplex, kSparse, kDense };
inline constexpr Family kAllFamilies[] = {Family::kNone, Family::kSimple, Family::kComplex, Family::kSparse,
                                          Family::kDense};
std::string_view family_name(Family f);  // "none", "simple", ...
std::optional<Family> parse_family(std::string_view name);

// none: no obstacles; simple: 1-2 obstacles between a start box and the target;
// complex: 10-15 mixed; sparse: 8-12 at 6-10 % coverage, target at the centre;
// dense: 25-35 at 20-25 % coverage with narrow passages, target at the centre.
// Always >= kTargetKeepOut free around the target and target_reachable().
// A moving target gets kTargetSpeed and a per-episode random heading.
// Throws tools::Error if kGeneratorMaxAttempts candidates all fail.
Layout generate_layout(Family family, bool moving_target, Rng& rng);
// A random family and a random target motion.
Layout random_training_layout(Rng& rng);

// A 4-connected path of kReachCell cells whose centres have clearance >=
// kReachClearance joins the target to every cell where the start rule's position
// conditions hold, and at least one such cell exists.
bool target_reachable(const Layout& layout);

// Row-major cells of `cell` metres (row 0 at y = 0): 1 where some heading gives an
// allowed start (start_position_allowed at the cell centre).
struct StartMask {
  double cell = 0;
  int cols = 0;
  int rows = 0;
  std::vector<unsigned char> allowed;
};
StartMask start_mask(const Layout& layout, double cell = kPlotStartCell);

}  // namespace arcpilot::world
