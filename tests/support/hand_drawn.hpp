#pragma once
// Strokes as a hand draws them, for tests and benchmarks: a shape's outline (a closed curve given by its
// radius per angle) sampled unevenly (the pen speeds up and slows down), with jitter (a wandering hand:
// a smooth drift plus sample noise), dropped samples, a pen resting on one spot, and an end that
// overshoots past the start. Deterministic per seed.
#include <cmath>
#include <functional>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "engine/geom/polyline.hpp"

namespace plushie::test {

struct HandDrawnShape {
  std::string name;
  // Radius (cm) at angle a (radians, any: it is periodic): a star-shaped outline about the origin.
  std::function<double(double)> radius;
};

// Six shapes of different character: round, elongated, lobed, with a neck, concave, and a pear.
inline std::vector<HandDrawnShape> hand_drawn_shapes() {
  using std::cos;
  using std::sin;
  return {
      {"circle", [](double) { return 8.0; }},
      {"ellipse", [](double a) { return 9.0 * 4.5 / std::hypot(4.5 * cos(a), 9.0 * sin(a)); }},
      {"blob", [](double a) { return 7.0 * (1.0 + 0.18 * cos(3 * a) + 0.08 * sin(5 * a)); }},
      {"peanut", [](double a) { return 7.0 * (1.0 + 0.35 * cos(2 * a)); }},  // a neck at +-90 degrees
      {"bean", [](double a) {  // a dent at the top: a concave side
         const double d = std::remainder(a - std::numbers::pi / 2, 2 * std::numbers::pi);
         return 7.0 * (1.0 - 0.25 * std::exp(-d * d / 0.36));
       }},
      {"pear", [](double a) { return 6.0 * (1.0 + 0.3 * sin(a) + 0.1 * cos(2 * a)); }},
  };
}

struct HandDrawing {
  double jitter = 0.003;       // the hand's wander, a fraction of the shape's size (about 0.3%)
  double spacing = 0.004;      // mean sample spacing, a fraction of the perimeter
  double overshoot = 0.04;     // the end runs on past the start by this fraction of the perimeter
  unsigned seed = 1;
};

// The edge length at which create meshes a stroke into about `vertices` vertices (front and back): the
// pillow estimate 4 A / (sqrt(3) h^2), which the mesher exceeds by about 2.2 x.
inline double edge_length_for(const Polyline2& stroke, double vertices) {
  return std::sqrt(2.2 * 4.0 * std::abs(signed_area(stroke)) / (std::sqrt(3.0) * vertices));
}

// The clean outline of `shape`, n points counter-clockwise.
inline Polyline2 clean_outline(const HandDrawnShape& shape, int n = 2000) {
  Polyline2 p;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * std::numbers::pi * i / n;
    p.emplace_back(shape.radius(a) * std::cos(a), shape.radius(a) * std::sin(a));
  }
  return p;
}

// The outline of `shape` as drawn by hand: counter-clockwise, not closed by a repeated point, starting
// at a seeded angle.
inline Polyline2 hand_drawn(const HandDrawnShape& shape, const HandDrawing& how = {}) {
  std::mt19937 rng(how.seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double size = bounding_box(clean_outline(shape)).diagonal().norm();
  // The wander: a few random low modes of the angle (a hand drifts smoothly), plus per-sample noise.
  double mode_amp[4], mode_phase[4];
  for (int k = 0; k < 4; ++k) {
    mode_amp[k] = how.jitter * size * 0.6 * normal(rng) / (k + 1);
    mode_phase[k] = 2 * std::numbers::pi * uni(rng);
  }
  const double start = 2 * std::numbers::pi * uni(rng);
  const double total = 2 * std::numbers::pi * (1.0 + how.overshoot);
  Polyline2 stroke;
  double a = 0.0;
  const double mean_step = 2 * std::numbers::pi * how.spacing;
  while (a < total) {
    const double t = start + a;
    const double r = shape.radius(t);
    double wander = 0.0;
    for (int k = 0; k < 4; ++k) wander += mode_amp[k] * std::sin((6 + 5 * k) * t + mode_phase[k]);
    const double noise = how.jitter * size * 0.4 * normal(rng);
    const double rr = r + wander + noise;
    if (uni(rng) > 0.05) stroke.emplace_back(rr * std::cos(t), rr * std::sin(t));  // 5% of samples dropped
    if (!stroke.empty() && uni(rng) < 0.01)
      for (int k = 0; k < 3; ++k) stroke.push_back(stroke.back());  // a resting pen
    // The pen's speed varies along the stroke: spacing from a fifth to twice the mean.
    a += mean_step * (0.2 + 1.8 * uni(rng)) * (0.5 + 0.5 * std::sin(3 * t) * std::sin(3 * t) + 0.25);
  }
  return stroke;
}

// An arch from a to b as a hand draws it: rising `height` across the line between them, uneven spacing,
// a wandering hand (0.5% of its length), a small hook at its start.
inline Polyline2 hand_arch(Eigen::Vector2d a, Eigen::Vector2d b, double height, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0.4, 1.6);
  std::normal_distribution<double> normal(0.0, 1.0);
  const Eigen::Vector2d d = b - a;
  const Eigen::Vector2d up(-d.y() / d.norm(), d.x() / d.norm());
  const double wander = 0.005 * (d.norm() + 2.0 * height);
  Polyline2 pts;
  for (double t = 0.0; t < 1.0; t += 0.02 * uni(rng)) {
    const double rise = height * std::pow(std::sin(3.14159265 * t), 0.7);
    const double bulge = 0.15 * d.norm() * std::sin(6.2831853 * t) * std::sin(3.14159265 * t);  // wider above the base
    pts.push_back(a + t * d - bulge * d.normalized() + rise * up + wander * normal(rng) * up);
  }
  pts.push_back(b);
  return pts;
}

}  // namespace plushie::test
