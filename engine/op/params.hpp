#pragma once
// Reading and checking the fields of a design file. Every check throws InputError with the field's JSON
// path, so a message reads like `$.ops[2].stroke[14]: coordinate 0 is not a number`. The limits are documented in
// docs/design-file.md.
#include <nlohmann/json.hpp>
#include <initializer_list>
#include <string>
#include <string_view>

#include "engine/core/view.hpp"
#include "engine/geom/polyline.hpp"

namespace plushie::params {

inline constexpr double kMaxCoordinate = 10000.0;      // cm: strokes stay within +-100 m
inline constexpr size_t kMaxStrokePoints = 100000;
inline constexpr size_t kMaxOps = 10000;
inline constexpr size_t kMaxFileBytes = 64u << 20;     // 64 MiB
inline constexpr double kMinEdgeLength = 1e-3;         // cm
inline constexpr double kMaxEdgeLength = 1000.0;       // cm
inline constexpr double kMaxVertices = 2.0e6;          // estimated cloth vertices of one operation

// A name from the file as a message may show it: control characters as \u00XX (a name cannot break the
// line or drive the terminal), at most max_bytes of it (cut at a character) and then "...".
std::string printable_name(std::string_view name, size_t max_bytes = 40);
// Throws when obj has a key not in allowed.
void check_fields(const nlohmann::json& obj, std::initializer_list<std::string_view> allowed, const std::string& path);
// A list of [x, y] points, each finite and within kMaxCoordinate; at most kMaxStrokePoints.
Polyline2 read_stroke(const nlohmann::json& obj, const char* key, const std::string& path);
// A finite number in [lo, hi]; `fallback` when the key is absent.
double read_number(const nlohmann::json& obj, const char* key, const std::string& path, double lo, double hi,
                   double fallback);
// One [x, y] point, each coordinate finite and within kMaxCoordinate; `what` names its fields in the
// messages ("x, y" or "u, v").
Eigen::Vector2d read_point(const nlohmann::json& obj, const char* key, const std::string& path, const char* what = "x, y");
// A length for a message: "0.42 cm", "12.5 cm" (two or three significant digits).
std::string centimetres(double cm);
// {"yaw": deg, "pitch": deg}; the front view when absent.
View read_view(const nlohmann::json& obj, const std::string& path);

}  // namespace plushie::params
