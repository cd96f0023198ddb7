#include "arcpilot/world/generator.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

#include "arcpilot/tools/error.hpp"
#include "arcpilot/world/geometry.hpp"
#include "arcpilot/world/start.hpp"

namespace arcpilot::world {
namespace {

constexpr double kTwoPi = 2 * cfg::kPi;

double round_cm(double v) { return std::round(v * 100.0) / 100.0; }

// An obstacle centred on the origin; bound = radius of its bounding circle.
struct Shape {
  bool is_circle = true;
  double r = 0;
  std::vector<Vec2> v;
  double bound = 0;
};

Shape make_shape(Rng& rng, double area, bool circle) {
  Shape s;
  s.is_circle = circle;
  if (circle) {
    s.r = std::sqrt(area / cfg::kPi);
    s.bound = s.r;
    return s;
  }
  // Points on an ellipse in angular order are in convex position; the jitter
  // keeps every gap at least 0.4 of the even spacing.
  const auto n = static_cast<int>(rng.uniform_int(kPolygonMinVertices, kPolygonMaxVertices));
  const double step = kTwoPi / n;
  const double aspect = rng.uniform(0.6, 1.0);
  const double rot = rng.uniform(0, kTwoPi);
  Polygon unit;
  for (int k = 0; k < n; ++k) {
    const double th = k * step + rng.uniform(-0.3, 0.3) * step;
    const Vec2 e{std::cos(th), aspect * std::sin(th)};
    unit.v.push_back({e.x * std::cos(rot) - e.y * std::sin(rot), e.x * std::sin(rot) + e.y * std::cos(rot)});
  }
  const double scale = std::sqrt(area / std::abs(polygon_area(unit)));
  for (Vec2& p : unit.v) {
    p = scale * p;
    s.bound = std::max(s.bound, norm(p));
  }
  s.v = std::move(unit.v);
  return s;
}

// Adds the shape at centre c (coordinates rounded to 1 cm, so a written file reads
// back the same layout). False when rounding spoiled the polygon.
bool add_shape(Layout& l, const Shape& s, Vec2 c) {
  if (s.is_circle) {
    l.circles.push_back({{round_cm(c.x), round_cm(c.y)}, round_cm(s.r)});
    return true;
  }
  Polygon p;
  for (Vec2 q : s.v) p.v.push_back({round_cm(c.x + q.x), round_cm(c.y + q.y)});
  if (!normalise_polygon(p).empty()) return false;
  l.polygons.push_back(std::move(p));
  return true;
}

struct Placed {
  Vec2 c;
  double bound;
};

// Places a shape at a centre drawn by `draw` until it keeps `gap` to every placed
// bounding circle, kWallGap to the walls and kTargetKeepOut to the target.
bool place(Layout& l, std::vector<Placed>& placed, const Shape& s, double gap, Rng& rng,
           const std::function<Vec2()>& draw, int tries = 400) {
  for (int t = 0; t < tries; ++t) {
    const Vec2 c = draw();
    const double m = s.bound + kWallGap;
    if (c.x < m || c.x > l.size - m || c.y < m || c.y > l.size - m) continue;
    if (norm(c - l.target.start) < s.bound + kTargetKeepOut) continue;
    bool ok = true;
    for (const Placed& p : placed) ok = ok && norm(c - p.c) >= s.bound + p.bound + gap;
    if (!ok) continue;
    if (!add_shape(l, s, c)) return false;
    placed.push_back({c, s.bound});
    return true;
  }
  (void)rng;
  return false;
}

// Count, radius and gap from the family's table; where each shape goes, from `draw`.
bool place_family(Layout& l, const PlacedFamily& f, Rng& rng, const std::function<Vec2()>& draw) {
  const auto n = static_cast<int>(rng.uniform_int(f.count_min, f.count_max));
  std::vector<Placed> placed;
  for (int i = 0; i < n; ++i) {
    const double r = rng.uniform(f.radius_min, f.radius_max);
    const Shape s = make_shape(rng, cfg::kPi * r * r, rng.uniform() < kCircleShare);
    if (!place(l, placed, s, f.gap, rng, draw)) return false;
  }
  return true;
}

Vec2 random_target(Rng& rng, double size) {
  return {round_cm(rng.uniform(kTargetWallMargin, size - kTargetWallMargin)),
          round_cm(rng.uniform(kTargetWallMargin, size - kTargetWallMargin))};
}

// Scatters n obstacles of about total_area over the arena.
bool scatter(Layout& l, Rng& rng, int n, double total_area, double area_jitter, double gap) {
  std::vector<double> areas;
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    areas.push_back(rng.uniform(1 - area_jitter, 1 + area_jitter));
    sum += areas.back();
  }
  // Scaled to the exact total: shapes do not overlap, so this is the coverage.
  for (double& a : areas) a *= total_area / sum;
  std::sort(areas.rbegin(), areas.rend());  // big first packs better
  std::vector<Placed> placed;
  const auto anywhere = [&] { return Vec2{rng.uniform(0, l.size), rng.uniform(0, l.size)}; };
  for (double a : areas) {
    const Shape s = make_shape(rng, a, rng.uniform() < kCircleShare);
    if (!place(l, placed, s, gap, rng, anywhere)) return false;
  }
  return true;
}

// Aims at a coverage inside the family's range, 1 point from either end, and
// accepts the layout only when the coverage reached lies in the range.
bool scatter_family(Layout& l, const ScatteredFamily& f, Rng& rng) {
  const auto n = static_cast<int>(rng.uniform_int(f.count_min, f.count_max));
  const double goal = rng.uniform(f.coverage_min + 0.01, f.coverage_max - 0.01);
  if (!scatter(l, rng, n, goal * (l.size * l.size), kScatterAreaJitter, f.gap)) return false;
  const double cov = coverage(l);
  return cov >= f.coverage_min && cov <= f.coverage_max;
}

bool build(Layout& l, Family f, Rng& rng) {
  const Vec2 centre{l.size / 2, l.size / 2};
  switch (f) {
    case Family::kNone: l.target.start = random_target(rng, l.size); return true;
    case Family::kSimple: {
      Vec2 t;
      do {
        t = random_target(rng, l.size);
      } while (norm(t - centre) < kSimpleTargetOffCentre);
      l.target.start = t;
      const Vec2 b = centre - 0.9 * (t - centre);
      l.start_rule.region_min = {std::max(0.0, round_cm(b.x - kSimpleStartHalf)),
                                 std::max(0.0, round_cm(b.y - kSimpleStartHalf))};
      l.start_rule.region_max = {std::min(l.size, round_cm(b.x + kSimpleStartHalf)),
                                 std::min(l.size, round_cm(b.y + kSimpleStartHalf))};
      const Vec2 along = t - b;
      const Vec2 across = (1.0 / norm(along)) * Vec2{-along.y, along.x};
      // Two statements: the operands of + are unsequenced, and compilers draw them in
      // different orders (GCC's order is the one the shipped env2 and env5 were made with).
      const auto between = [&] {
        const double off = rng.uniform(-25, 25);
        const double along_share = rng.uniform(0.35, 0.65);
        return b + along_share * along + off * across;
      };
      return place_family(l, kSimpleFamily, rng, between);
    }
    case Family::kComplex: {
      l.target.start = random_target(rng, l.size);
      const auto anywhere = [&] { return Vec2{rng.uniform(0, l.size), rng.uniform(0, l.size)}; };
      return place_family(l, kComplexFamily, rng, anywhere);
    }
    case Family::kSparse: l.target.start = centre; return scatter_family(l, kSparseFamily, rng);
    case Family::kDense: l.target.start = centre; return scatter_family(l, kDenseFamily, rng);
  }
  return false;
}

}  // namespace

std::string_view family_name(Family f) {
  switch (f) {
    case Family::kNone: return "none";
    case Family::kSimple: return "simple";
    case Family::kComplex: return "complex";
    case Family::kSparse: return "sparse";
    case Family::kDense: return "dense";
  }
  return "unknown";
}

std::optional<Family> parse_family(std::string_view name) {
  for (Family f : kAllFamilies) {
    if (family_name(f) == name) return f;
  }
  return std::nullopt;
}

Layout generate_layout(Family family, bool moving_target, Rng& rng) {
  for (int attempt = 0; attempt < kGeneratorMaxAttempts; ++attempt) {
    Layout l;
    l.name = "generated-" + std::string(family_name(family));
    l.seed = rng.next_u64() >> 12;
    if (moving_target) {
      l.target.speed = kTargetSpeed;
      l.target.random_heading = true;
    }
    if (!build(l, family, rng)) continue;
    if (obstacle_distance(l, l.target.start) < kTargetKeepOut) continue;
    if (!target_reachable(l)) continue;
    return l;
  }
  throw tools::Error("layout generator: no valid '" + std::string(family_name(family)) + "' layout after " +
                     std::to_string(kGeneratorMaxAttempts) + " attempts");
}

Layout random_training_layout(Rng& rng) {
  const auto f = kAllFamilies[rng.uniform_int(0, std::size(kAllFamilies) - 1)];
  const bool moving = rng.uniform() < 0.5;
  return generate_layout(f, moving, rng);
}

bool target_reachable(const Layout& l) {
  const double cell = kReachCell;
  const int n = static_cast<int>(std::ceil(l.size / cell));
  const auto idx = [n](int i, int j) {
    return static_cast<std::size_t>(j) * static_cast<std::size_t>(n) + static_cast<std::size_t>(i);
  };
  const auto centre_of = [cell](int i, int j) { return Vec2{(i + 0.5) * cell, (j + 0.5) * cell}; };
  const StartRule& rule = l.start_rule;
  // Clearance capped at `cap`: each obstacle only touches cells within cap of it.
  const double cap = std::max(kReachClearance, rule.min_clearance) + cell;
  std::vector<double> cc(static_cast<std::size_t>(n) * static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const Vec2 p = centre_of(i, j);
      cc[idx(i, j)] = std::min({cap, p.x, l.size - p.x, p.y, l.size - p.y});
    }
  }
  const auto lower = [&](Vec2 lo, Vec2 hi, const std::function<double(Vec2)>& dist) {
    const int i0 = std::max(0, static_cast<int>(std::floor((lo.x - cap) / cell)));
    const int i1 = std::min(n - 1, static_cast<int>(std::floor((hi.x + cap) / cell)));
    const int j0 = std::max(0, static_cast<int>(std::floor((lo.y - cap) / cell)));
    const int j1 = std::min(n - 1, static_cast<int>(std::floor((hi.y + cap) / cell)));
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        double& v = cc[idx(i, j)];
        v = std::min(v, dist(centre_of(i, j)));
      }
    }
  };
  for (const Circle& c : l.circles) {
    lower(c.c - Vec2{c.r, c.r}, c.c + Vec2{c.r, c.r}, [&](Vec2 p) { return std::max(0.0, norm(p - c.c) - c.r); });
  }
  for (const Polygon& poly : l.polygons) {
    Vec2 lo = poly.v[0], hi = poly.v[0];
    for (Vec2 v : poly.v) {
      lo = {std::min(lo.x, v.x), std::min(lo.y, v.y)};
      hi = {std::max(hi.x, v.x), std::max(hi.y, v.y)};
    }
    lower(lo, hi, [&](Vec2 p) { return polygon_distance(poly, p); });
  }
  const int ti = std::clamp(static_cast<int>(std::floor(l.target.start.x / cell)), 0, n - 1);
  const int tj = std::clamp(static_cast<int>(std::floor(l.target.start.y / cell)), 0, n - 1);
  if (cc[idx(ti, tj)] < kReachClearance) return false;
  std::vector<unsigned char> seen(cc.size(), 0);
  std::vector<std::pair<int, int>> queue{{ti, tj}};
  seen[idx(ti, tj)] = 1;
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const auto [i, j] = queue[head];
    const int di[] = {1, -1, 0, 0};
    const int dj[] = {0, 0, 1, -1};
    for (int k = 0; k < 4; ++k) {
      const int a = i + di[k], b = j + dj[k];
      if (a < 0 || b < 0 || a >= n || b >= n) continue;
      const std::size_t q = idx(a, b);
      if (seen[q] || cc[q] < kReachClearance) continue;
      seen[q] = 1;
      queue.push_back({a, b});
    }
  }
  std::size_t eligible = 0;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const Vec2 p = centre_of(i, j);
      if (p.x < rule.region_min.x || p.x > rule.region_max.x || p.y < rule.region_min.y || p.y > rule.region_max.y) {
        continue;
      }
      if (cc[idx(i, j)] < rule.min_clearance || norm(p - l.target.start) < rule.min_target_distance) continue;
      if (!seen[idx(i, j)]) return false;
      ++eligible;
    }
  }
  return eligible > 0;
}

StartMask start_mask(const Layout& l, double cell) {
  StartMask m;
  m.cell = cell;
  m.cols = m.rows = static_cast<int>(std::ceil(l.size / cell));
  m.allowed.assign(static_cast<std::size_t>(m.cols) * static_cast<std::size_t>(m.rows), 0);
  for (int j = 0; j < m.rows; ++j) {
    for (int i = 0; i < m.cols; ++i) {
      const Vec2 p{(i + 0.5) * cell, (j + 0.5) * cell};
      m.allowed[static_cast<std::size_t>(j) * static_cast<std::size_t>(m.cols) + static_cast<std::size_t>(i)] =
          start_position_allowed(l, p) ? 1 : 0;
    }
  }
  return m;
}

}  // namespace arcpilot::world
