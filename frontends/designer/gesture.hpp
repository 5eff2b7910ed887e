#pragma once
// What a stroke means (paper, section 2.1): the interface infers the operation from where a stroke starts
// and ends relative to the model, so there are no tool buttons to pick for sketching.
//
//   empty canvas, closed stroke                      -> create a model from the silhouette
//   starts outside, crosses the model, ends outside   -> cut
//   starts and ends on the model                      -> add a part (fat and thin suggestions)
//   a drag that starts on the background near a seam -> pull the seam
//
// Pure functions of screen-space geometry, unit-tested without a window.
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

namespace plushie::designer {

enum class GestureKind { None, Create, Cut, Part, Pull };
const char* gesture_name(GestureKind kind);

struct Gesture {
  GestureKind kind = GestureKind::None;
  std::string why;  // for None: what the user should do instead
};

// stroke: window pixels; on_model: whether each stroke point lies over the model's silhouette.
Gesture classify_stroke(const std::vector<Eigen::Vector2d>& stroke, const std::vector<bool>& on_model,
                        bool model_empty);

// Distance from p to the nearest of some screen polylines (a seam drawn on screen); infinity if none.
double distance_to_polylines(const Eigen::Vector2d& p, const std::vector<std::vector<Eigen::Vector2d>>& lines);

// A drag starting on the background this close to a seam (pixels) pulls it.
inline constexpr double kSeamGrabPixels = 12.0;

}  // namespace plushie::designer
