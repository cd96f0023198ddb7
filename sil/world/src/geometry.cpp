#include "arcpilot/world/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace arcpilot::world {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Vec2 unit(Vec2 a) {
  const double n = norm(a);
  return n > 0 ? (1.0 / n) * a : Vec2{1, 0};
}

// Outward normal (unnormalised) of CCW edge a->b.
Vec2 outward(Vec2 a, Vec2 b) { return {b.y - a.y, a.x - b.x}; }

bool inside_arena_open(const Layout& l, Vec2 p) { return p.x > 0 && p.x < l.size && p.y > 0 && p.y < l.size; }

// Cyrus-Beck clip of o + t d against a convex CCW polygon. Returns the entry
// parameter range [t_in, t_out] (t_in may be negative when o is inside) and the
// edge that bounds t_in; false when the line misses.
struct Clip {
  double t_in = -kInf;
  double t_out = kInf;
  std::size_t in_edge = 0;
  std::size_t nearest_edge = 0;  // edge with the largest signed distance (for inside)
};
bool clip_polygon(const Polygon& poly, Vec2 o, Vec2 d, Clip& c) {
  const std::size_t n = poly.v.size();
  double best = -kInf;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = poly.v[i];
    const Vec2 b = poly.v[(i + 1) % n];
    const Vec2 nrm = outward(a, b);
    const double num = dot(nrm, o - a);
    const double den = dot(nrm, d);
    const double len = norm(nrm);
    if (num / len > best) {
      best = num / len;
      c.nearest_edge = i;
    }
    if (den == 0) {
      if (num > 0) return false;
      continue;
    }
    const double t = -num / den;
    if (den < 0) {
      if (t > c.t_in) {
        c.t_in = t;
        c.in_edge = i;
      }
    } else {
      c.t_out = std::min(c.t_out, t);
    }
  }
  return c.t_in <= c.t_out;
}

Vec2 edge_normal(const Polygon& poly, std::size_t i) {
  return unit(outward(poly.v[i], poly.v[(i + 1) % poly.v.size()]));
}

double segment_distance(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double len2 = dot(ab, ab);
  double t = len2 > 0 ? dot(p - a, ab) / len2 : 0;
  t = std::clamp(t, 0.0, 1.0);
  return norm(p - (a + t * ab));
}

// Marks raster cells (centres) covered by a shape, visiting only its bounding box.
template <typename Inside>
void raster(std::vector<unsigned char>& grid, int cells, double cell, Vec2 lo, Vec2 hi, Inside inside) {
  const auto first = [&](double v) { return std::max(0, static_cast<int>(std::floor(v / cell))); };
  const auto last = [&](double v) { return std::min(cells - 1, static_cast<int>(std::floor(v / cell))); };
  for (int j = first(lo.y); j <= last(hi.y); ++j) {
    for (int i = first(lo.x); i <= last(hi.x); ++i) {
      const Vec2 p{(i + 0.5) * cell, (j + 0.5) * cell};
      if (inside(p))
        grid[static_cast<std::size_t>(j) * static_cast<std::size_t>(cells) + static_cast<std::size_t>(i)] = 1;
    }
  }
}

bool segments_touch(Vec2 p1, Vec2 p2, Vec2 q1, Vec2 q2) {
  const auto orient = [](Vec2 a, Vec2 b, Vec2 c) {
    const double v = cross(b - a, c - a);
    return (v > 0) - (v < 0);
  };
  const auto on_seg = [](Vec2 a, Vec2 b, Vec2 p) {
    return std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= p.y &&
           p.y <= std::max(a.y, b.y);
  };
  const int o1 = orient(p1, p2, q1), o2 = orient(p1, p2, q2);
  const int o3 = orient(q1, q2, p1), o4 = orient(q1, q2, p2);
  if (o1 != o2 && o3 != o4) return true;
  if (o1 == 0 && on_seg(p1, p2, q1)) return true;
  if (o2 == 0 && on_seg(p1, p2, q2)) return true;
  if (o3 == 0 && on_seg(q1, q2, p1)) return true;
  if (o4 == 0 && on_seg(q1, q2, p2)) return true;
  return false;
}

}  // namespace

RayHit cast_ray_hit(const Layout& l, Vec2 o, Vec2 d, double range) {
  RayHit best;
  best.t = kInf;
  const auto take = [&](double t, Vec2 n) {
    if (t < best.t) {
      best.hit = true;
      best.t = t;
      best.normal = n;
    }
  };
  // Walls: the arena is convex, so from inside the first wall is the nearest exit.
  if (!inside_arena_open(l, o)) {
    Vec2 n{1, 0};
    if (o.x >= l.size)
      n = {-1, 0};
    else if (o.y <= 0)
      n = {0, 1};
    else if (o.y >= l.size)
      n = {0, -1};
    take(0, n);
  } else {
    if (d.x > 0) take((l.size - o.x) / d.x, {-1, 0});
    if (d.x < 0) take(-o.x / d.x, {1, 0});
    if (d.y > 0) take((l.size - o.y) / d.y, {0, -1});
    if (d.y < 0) take(-o.y / d.y, {0, 1});
  }
  for (const Circle& c : l.circles) {
    const Vec2 m = o - c.c;
    const double cc = dot(m, m) - c.r * c.r;
    if (cc <= 0) {
      take(0, unit(m));
      continue;
    }
    const double b = dot(m, d);
    const double disc = b * b - cc;
    if (disc < 0) continue;
    const double t = -b - std::sqrt(disc);
    if (t < 0) continue;
    take(t, unit((o + t * d) - c.c));
  }
  for (const Polygon& p : l.polygons) {
    Clip c;
    if (!clip_polygon(p, o, d, c) || c.t_out < 0) continue;
    if (c.t_in <= 0) {
      take(0, edge_normal(p, c.nearest_edge));
    } else {
      take(c.t_in, edge_normal(p, c.in_edge));
    }
  }
  if (!best.hit || best.t > range) return RayHit{};
  return best;
}

double cast_ray(const Layout& l, Vec2 o, double angle, double range) {
  const RayHit h = cast_ray_hit(l, o, {std::cos(angle), std::sin(angle)}, range);
  return h.hit ? h.t : range;
}

bool inside_polygon(const Polygon& poly, Vec2 p) {
  const std::size_t n = poly.v.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (cross(poly.v[(i + 1) % n] - poly.v[i], p - poly.v[i]) < 0) return false;
  }
  return n >= 3;
}

double polygon_distance(const Polygon& poly, Vec2 p) {
  if (inside_polygon(poly, p)) return 0;
  double best = kInf;
  const std::size_t n = poly.v.size();
  for (std::size_t i = 0; i < n; ++i) {
    best = std::min(best, segment_distance(p, poly.v[i], poly.v[(i + 1) % n]));
  }
  return best;
}

double polygon_area(const Polygon& poly) {
  double a = 0;
  const std::size_t n = poly.v.size();
  for (std::size_t i = 0; i < n; ++i) a += cross(poly.v[i], poly.v[(i + 1) % n]);
  return 0.5 * a;
}

double obstacle_distance(const Layout& l, Vec2 p) {
  double best = kInf;
  for (const Circle& c : l.circles) best = std::min(best, std::max(0.0, norm(p - c.c) - c.r));
  for (const Polygon& poly : l.polygons) best = std::min(best, polygon_distance(poly, p));
  return best;
}

double clearance(const Layout& l, Vec2 p) {
  if (!inside_arena_open(l, p)) return 0;
  const double wall = std::min(std::min(p.x, l.size - p.x), std::min(p.y, l.size - p.y));
  return std::min(wall, obstacle_distance(l, p));
}

bool inside_obstacle(const Layout& l, Vec2 p) {
  for (const Circle& c : l.circles) {
    if (norm(p - c.c) <= c.r) return true;
  }
  for (const Polygon& poly : l.polygons) {
    if (inside_polygon(poly, p)) return true;
  }
  return false;
}

bool segment_blocked(const Layout& l, Vec2 a, Vec2 b) {
  if (!inside_arena_open(l, a) || !inside_arena_open(l, b)) return true;
  for (const Circle& c : l.circles) {
    if (segment_distance(c.c, a, b) <= c.r) return true;
  }
  const Vec2 d = b - a;
  for (const Polygon& poly : l.polygons) {
    Clip c;
    if (clip_polygon(poly, a, d, c) && c.t_in <= 1 && c.t_out >= 0) return true;
  }
  return false;
}

double coverage(const Layout& l) {
  const int cells = static_cast<int>(std::ceil(l.size / kCoverageCell));
  std::vector<unsigned char> grid(static_cast<std::size_t>(cells) * static_cast<std::size_t>(cells), 0);
  for (const Circle& c : l.circles) {
    raster(grid, cells, kCoverageCell, c.c - Vec2{c.r, c.r}, c.c + Vec2{c.r, c.r},
           [&](Vec2 p) { return norm(p - c.c) <= c.r; });
  }
  for (const Polygon& poly : l.polygons) {
    Vec2 lo{kInf, kInf}, hi{-kInf, -kInf};
    for (Vec2 v : poly.v) {
      lo = {std::min(lo.x, v.x), std::min(lo.y, v.y)};
      hi = {std::max(hi.x, v.x), std::max(hi.y, v.y)};
    }
    raster(grid, cells, kCoverageCell, lo, hi, [&](Vec2 p) { return inside_polygon(poly, p); });
  }
  std::size_t covered = 0;
  for (unsigned char g : grid) covered += g;
  return static_cast<double>(covered) / static_cast<double>(grid.size());
}

std::string normalise_polygon(Polygon& poly) {
  const std::size_t n = poly.v.size();
  if (n < static_cast<std::size_t>(kPolygonMinVertices) || n > static_cast<std::size_t>(kPolygonMaxVertices)) {
    return "polygon has " + std::to_string(n) + " vertices (" + std::to_string(kPolygonMinVertices) + " to " +
           std::to_string(kPolygonMaxVertices) + " allowed)";
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      if (poly.v[i] == poly.v[j]) {
        return "polygon repeats a vertex (vertices " + std::to_string(i + 1) + " and " + std::to_string(j + 1) + ")";
      }
    }
  }
  // Non-adjacent edges must not meet.
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;
      if (segments_touch(poly.v[i], poly.v[(i + 1) % n], poly.v[j], poly.v[(j + 1) % n])) {
        return "self-intersecting polygon (edges " + std::to_string(i + 1) + " and " + std::to_string(j + 1) + " meet)";
      }
    }
  }
  int sign = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 e1 = poly.v[(i + 1) % n] - poly.v[i];
    const Vec2 e2 = poly.v[(i + 2) % n] - poly.v[(i + 1) % n];
    const double z = cross(e1, e2);
    const std::size_t vertex = (i + 1) % n + 1;
    if (z == 0) return "polygon has collinear edges at vertex " + std::to_string(vertex);
    const int s = z > 0 ? 1 : -1;
    if (sign == 0) sign = s;
    if (s != sign) return "non-convex polygon (it turns the other way at vertex " + std::to_string(vertex) + ")";
  }
  if (sign < 0) std::reverse(poly.v.begin(), poly.v.end());
  return {};
}

}  // namespace arcpilot::world
