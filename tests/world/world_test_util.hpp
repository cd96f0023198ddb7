// Small layouts for the world tests.
#pragma once

#include <initializer_list>

#include "arcpilot/world/geometry.hpp"
#include "arcpilot/world/layout.hpp"

namespace arcpilot::world::test {

inline Polygon poly(std::initializer_list<Vec2> v) {
  Polygon p{std::vector<Vec2>(v)};
  (void)normalise_polygon(p);
  return p;
}
inline Polygon rect(double x0, double y0, double x1, double y1) {
  return poly({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}});
}
inline Layout empty_layout() {
  Layout l;
  l.name = "test";
  l.target.start = {250, 250};
  return l;
}

}  // namespace arcpilot::world::test
