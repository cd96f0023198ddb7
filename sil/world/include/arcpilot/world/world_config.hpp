// World-only constants (SPEC §1-§2 and the procedural generator). The firmware's
// physical constants (V, dt, a_max, d_max, arena size) live in fw/arch.hpp.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "arcpilot/fw/arch.hpp"

namespace arcpilot::world {

// Episode end conditions (SPEC §1).
inline constexpr double kDMin1 = 2.0;   // collision clearance, m
inline constexpr double kDMin2 = 20.0;  // capture distance, m
inline constexpr std::uint32_t kMaxTicks = 500;

// Target motion.
inline constexpr double kTargetSpeed = 0.8;  // m/s, moving targets
inline constexpr double kTargetSkin = 1e-6;  // m kept between a bouncing target and a surface
inline constexpr int kTargetMaxBounces = 8;  // per step

// Start rule (SPEC §1).
inline constexpr double kStartClearance = 10.0;   // m
inline constexpr double kStartMinD0 = 100.0;      // m
inline constexpr double kTurnCircleMargin = 1.0;  // m, on top of rho + d_min1
inline constexpr std::uint64_t kStartMaxAttempts = 100'000;
// Full-turn radius rho = 0.5 V dt cot(a_max / 2) (paper eq. 17), about 19.1 m.
inline double turn_radius() { return 0.5 * cfg::kSpeed * cfg::kDt / std::tan(cfg::kActionMax / 2); }

// Reward (SPEC §2).
inline constexpr double kLambda = 1.0;
inline constexpr double kSigma = -0.1;
inline constexpr double kTerminalK = 100.0;
inline constexpr double kAlpha = -0.01;

// Geometry grids.
inline constexpr double kCoverageCell = 0.5;  // m, coverage raster
inline constexpr double kReachCell = 2.0;  // m, reachability flood fill (3 m - half a cell >= d_min1 between centres)
inline constexpr double kReachClearance = 3.0;  // m, a cell centre this clear is passable
inline constexpr double kPlotStartCell = 5.0;   // m, start-region shading in plots

// Scenario file format, and the valid range of every value in it (checked at
// load; table "Valid ranges" in docs/SCENARIO_FORMAT.md).
inline constexpr int kScenarioVersion = 1;
inline constexpr int kPolygonMinVertices = 3;
inline constexpr int kPolygonMaxVertices = 8;
inline constexpr std::size_t kScenarioMaxFileBytes = 1u << 20;  // a 256-obstacle file is about 64 KiB
inline constexpr std::size_t kScenarioNameMaxBytes = 64;
inline constexpr std::size_t kScenarioDescriptionMaxBytes = 256;
inline constexpr std::size_t kScenarioMaxObstacles = 256;  // circles + polygons
// Smallest arena that holds a start with a clear turn circle: 2 (rho + d_min1 + 1 m) is about 44 m.
inline constexpr double kArenaSizeMin = 50.0;
// Largest arena: its diagonal (1414 m) still fits the CAN D0 field (0..1600 m), and
// the coverage raster stays at 4e6 cells.
inline constexpr double kArenaSizeMax = 1000.0;
inline constexpr double kTargetSpeedMax = 10.0;            // m/s; SPEC's moving targets use kTargetSpeed
inline constexpr double kTargetHeadingMax = 2 * cfg::kPi;  // |heading| in rad (catches degrees)
// Seeds are TOML integers: 0 .. 2^63 - 1.
inline constexpr std::int64_t kScenarioSeedMax = std::numeric_limits<std::int64_t>::max();

// Procedural generator (families of SPEC §1).
inline constexpr double kTargetKeepOut = 25.0;     // m free around the target
inline constexpr double kTargetWallMargin = 60.0;  // random targets stay this far from walls
inline constexpr double kCircleShare = 0.4;        // share of circles among mixed obstacles
// The simple and complex families place a count of shapes, each of a radius
// drawn from a range, at least `gap` apart.
struct PlacedFamily {
  int count_min, count_max;
  double radius_min, radius_max;  // m, of the disc whose area the shape gets
  double gap;                     // m between bounding circles
};
// The simple family's gap is the complex family's value: the first generator
// shared one constant, and every shipped simple layout was drawn with it.
inline constexpr PlacedFamily kSimpleFamily{1, 2, 25.0, 45.0, 10.0};
inline constexpr PlacedFamily kComplexFamily{10, 15, 10.0, 30.0, 10.0};
inline constexpr double kSimpleTargetOffCentre = 130.0;  // m, target to arena centre
inline constexpr double kSimpleStartHalf = 80.0;         // m, half side of the start box
// The sparse and dense families scatter a count of shapes over the arena until
// the obstacle coverage lies in [coverage_min, coverage_max].
struct ScatteredFamily {
  int count_min, count_max;
  double coverage_min, coverage_max;
  double gap;  // m between bounding circles
};
inline constexpr ScatteredFamily kSparseFamily{8, 12, 0.06, 0.10, 25.0};
inline constexpr ScatteredFamily kDenseFamily{25, 35, 0.20, 0.25, 6.0};  // gap: 2 m either side of d_min1
inline constexpr double kScatterAreaJitter = 0.4;  // each shape's area is the mean times 1 +- this
inline constexpr double kWallGap = 8.0;            // obstacles keep this far from the walls
inline constexpr int kGeneratorMaxAttempts = 500;

}  // namespace arcpilot::world
