// The data a scenario describes: arena, obstacles, target, start rule, seed.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "arcpilot/world/world_config.hpp"

namespace arcpilot::world {

struct Vec2 {
  double x = 0;
  double y = 0;
};
inline Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
inline Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
inline Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
inline double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
inline double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
inline double norm(Vec2 a) { return std::sqrt(dot(a, a)); }
inline bool operator==(Vec2 a, Vec2 b) { return a.x == b.x && a.y == b.y; }

struct Circle {
  Vec2 c;
  double r = 0;
  bool operator==(const Circle&) const = default;
};

// Convex, 3-8 vertices, counter-clockwise once loaded or generated.
struct Polygon {
  std::vector<Vec2> v;
  bool operator==(const Polygon&) const = default;
};

struct TargetSpec {
  Vec2 start;
  double speed = 0;             // m/s; 0 = stationary
  double heading = 0;           // rad, world frame
  bool random_heading = false;  // moving target: heading drawn per episode
  bool operator==(const TargetSpec&) const = default;
};

// Where starts may be drawn (SPEC §1): inside region, clearance and target
// distance at least these, plus the turn-circle rule.
struct StartRule {
  double min_clearance = kStartClearance;
  double min_target_distance = kStartMinD0;
  Vec2 region_min{0, 0};
  Vec2 region_max{cfg::kArenaSize, cfg::kArenaSize};
  bool operator==(const StartRule&) const = default;
};

struct Layout {
  std::string name;
  std::string description;
  double size = cfg::kArenaSize;  // arena is [0, size] x [0, size]
  std::vector<Circle> circles;
  std::vector<Polygon> polygons;
  TargetSpec target;
  StartRule start_rule;
  std::uint64_t seed = 0;

  std::size_t obstacle_count() const { return circles.size() + polygons.size(); }
  // Member by member (0.0 == -0.0): what "the same layout" means for a round trip.
  bool operator==(const Layout&) const = default;
};

}  // namespace arcpilot::world
