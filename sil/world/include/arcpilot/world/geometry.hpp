// Geometric queries on a layout: ray casts, clearance, segment test, coverage.
// Touching counts as contact everywhere (a grazing ray hits, a touching segment is
// blocked), so the collision rule is never weaker than the geometry.
#pragma once

#include <string>

#include "arcpilot/world/layout.hpp"

namespace arcpilot::world {

// First surface along a ray. t = distance (the ray direction is unit length);
// normal is the unit surface normal there (either sign). hit = false: nothing
// within range.
struct RayHit {
  bool hit = false;
  double t = 0;
  Vec2 normal;
};
RayHit cast_ray_hit(const Layout& layout, Vec2 origin, Vec2 unit_dir, double range);

// Distance to the first obstacle or wall, `range` if none; 0 from inside an
// obstacle or outside the arena.
double cast_ray(const Layout& layout, Vec2 origin, double angle_world, double range);

// Distance to the nearest obstacle or wall, 0 inside an obstacle or outside.
double clearance(const Layout& layout, Vec2 p);
// Distance to the nearest obstacle only (walls ignored), 0 inside.
double obstacle_distance(const Layout& layout, Vec2 p);

// The segment a-b touches or crosses an obstacle, or leaves (or touches) the arena.
bool segment_blocked(const Layout& layout, Vec2 a, Vec2 b);

// p inside or on an obstacle.
bool inside_obstacle(const Layout& layout, Vec2 p);
bool inside_polygon(const Polygon& poly, Vec2 p);      // CCW, boundary counts
double polygon_distance(const Polygon& poly, Vec2 p);  // 0 inside
double polygon_area(const Polygon& poly);              // signed: > 0 for CCW

// Obstacle area / arena area, overlaps counted once (kCoverageCell raster).
double coverage(const Layout& layout);

// Checks a polygon (3-8 distinct vertices, simple, strictly convex) and makes it
// counter-clockwise. Returns an empty string when valid, else what is wrong.
std::string normalise_polygon(Polygon& poly);

}  // namespace arcpilot::world
