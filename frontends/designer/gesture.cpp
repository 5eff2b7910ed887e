#include "frontends/designer/gesture.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace plushie::designer {

const char* gesture_name(GestureKind kind) {
  switch (kind) {
    case GestureKind::Create: return "create";
    case GestureKind::Cut: return "cut";
    case GestureKind::Part: return "part";
    case GestureKind::Pull: return "pull";
    case GestureKind::None: break;
  }
  return "none";
}

Gesture classify_stroke(const std::vector<Eigen::Vector2d>& stroke, const std::vector<bool>& on_model,
                        bool model_empty) {
  double length = 0.0;
  for (size_t i = 1; i < stroke.size(); ++i) length += (stroke[i] - stroke[i - 1]).norm();
  if (stroke.size() < 3 || length < 10.0) return {GestureKind::None, "the stroke is too short"};
  if (model_empty) {
    // The create operation closes a nearly closed outline itself (it trims an overshoot, bridges a gap).
    const double gap = (stroke.front() - stroke.back()).norm();
    if (gap > std::max(30.0, 0.2 * length)) return {GestureKind::None, "draw a closed outline to create a model"};
    return {GestureKind::Create, ""};
  }
  const bool starts_on = on_model.front(), ends_on = on_model.back();
  const bool crosses = std::find(on_model.begin(), on_model.end(), true) != on_model.end();
  if (!starts_on && !ends_on) {
    if (crosses) return {GestureKind::Cut, ""};
    return {GestureKind::None, "draw across the model to cut it, or on it to add a part"};
  }
  if (starts_on && ends_on) return {GestureKind::Part, ""};
  return {GestureKind::None, "a cut starts and ends outside the model; a part starts and ends on it"};
}

double distance_to_polylines(const Eigen::Vector2d& p, const std::vector<std::vector<Eigen::Vector2d>>& lines) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& line : lines)
    for (size_t i = 0; i + 1 < line.size(); ++i) {
      const Eigen::Vector2d a = line[i], d = line[i + 1] - a;
      const double len2 = d.squaredNorm();
      const double t = len2 > 0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
      best = std::min(best, (a + t * d - p).norm());
    }
  return best;
}

}  // namespace plushie::designer
