#include "engine/op/params.hpp"

#include <cmath>
#include <sstream>

#include "engine/core/error.hpp"

namespace plushie::params {

namespace {
std::string fmt(double v) {
  std::ostringstream s;
  s.precision(12);  // 10000.0001 is not "10000"
  s << v;
  return s.str();
}
}  // namespace

std::string printable_name(std::string_view name, size_t max_bytes) {
  std::string out;
  size_t i = 0;
  for (; i < name.size() && i < max_bytes; ++i) {
    const auto c = static_cast<unsigned char>(name[i]);
    if (c < 0x20 || c == 0x7f) {
      static const char* hex = "0123456789abcdef";
      out += "\\u00";
      out += hex[c >> 4];
      out += hex[c & 15];
    } else {
      out += static_cast<char>(c);
    }
  }
  if (i < name.size()) {
    // Cut inside a UTF-8 character (the next byte continues it): drop the bytes of it already copied.
    if ((static_cast<unsigned char>(name[i]) & 0xc0) == 0x80) {
      while (!out.empty() && (static_cast<unsigned char>(out.back()) & 0xc0) == 0x80) out.pop_back();
      if (!out.empty() && static_cast<unsigned char>(out.back()) >= 0xc0) out.pop_back();
    }
    out += "...";
  }
  return out;
}

void check_fields(const nlohmann::json& obj, std::initializer_list<std::string_view> allowed, const std::string& path) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    bool ok = false;
    for (auto a : allowed) ok = ok || it.key() == a;
    if (!ok) {
      std::string names;
      for (auto a : allowed) names += (names.empty() ? "" : ", ") + std::string(a);
      throw InputError(path + "." + printable_name(it.key()) + ": unknown field (expected one of: " + names + ")");
    }
  }
}

Polyline2 read_stroke(const nlohmann::json& obj, const char* key, const std::string& path) {
  const std::string p = path + "." + key;
  auto it = obj.find(key);
  if (it == obj.end()) throw InputError(p + ": missing (a list of [x, y] points)");
  if (!it->is_array()) throw InputError(p + ": not a list of [x, y] points");
  if (it->size() > kMaxStrokePoints)
    throw InputError(p + ": " + std::to_string(it->size()) + " points, more than the limit of " +
                     std::to_string(kMaxStrokePoints));
  Polyline2 out;
  out.reserve(it->size());
  for (size_t i = 0; i < it->size(); ++i) {
    const auto& q = (*it)[i];
    const std::string qp = p + "[" + std::to_string(i) + "]";
    if (!q.is_array() || q.size() != 2) throw InputError(qp + ": not an [x, y] point");
    double c[2];
    for (int k = 0; k < 2; ++k) {
      if (!q[k].is_number()) throw InputError(qp + ": coordinate " + std::to_string(k) + " is not a number");
      c[k] = q[k].get<double>();
      if (!std::isfinite(c[k])) throw InputError(qp + ": coordinate is not finite");
      if (std::abs(c[k]) > kMaxCoordinate)
        throw InputError(qp + ": coordinate " + fmt(c[k]) + " cm is outside the limit of +-" + fmt(kMaxCoordinate) + " cm");
    }
    out.emplace_back(c[0], c[1]);
  }
  return out;
}

double read_number(const nlohmann::json& obj, const char* key, const std::string& path, double lo, double hi,
                   double fallback) {
  auto it = obj.find(key);
  if (it == obj.end()) return fallback;
  const std::string p = path + "." + key;
  if (!it->is_number()) throw InputError(p + ": not a number");
  const double v = it->get<double>();
  if (!std::isfinite(v) || v < lo || v > hi)
    throw InputError(p + ": " + fmt(v) + " is outside the allowed range [" + fmt(lo) + ", " + fmt(hi) + "]");
  return v;
}

Eigen::Vector2d read_point(const nlohmann::json& obj, const char* key, const std::string& path, const char* what) {
  const auto it = obj.find(key);
  const std::string field = path + "." + key;
  if (it == obj.end()) throw InputError(field + ": missing ([" + what + "])");
  const nlohmann::json& p = *it;
  if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
    throw InputError(field + ": not a point [" + what + "]");
  const Eigen::Vector2d q(p[0].get<double>(), p[1].get<double>());
  if (!q.allFinite() || q.cwiseAbs().maxCoeff() > kMaxCoordinate)
    throw InputError(field + ": coordinates must be finite and within +-" + fmt(kMaxCoordinate) + " cm");
  return q;
}

std::string centimetres(double cm) {
  std::ostringstream s;
  s.precision(cm < 1 ? 2 : 3);
  s << cm << " cm";
  return s.str();
}

View read_view(const nlohmann::json& obj, const std::string& path) {
  auto it = obj.find("view");
  if (it == obj.end()) return {};
  const std::string p = path + ".view";
  if (!it->is_object()) throw InputError(p + ": not an object like {\"yaw\": 0, \"pitch\": 0}");
  check_fields(*it, {"yaw", "pitch"}, p);
  View v;
  v.yaw_deg = read_number(*it, "yaw", p, -360.0, 360.0, 0.0);
  v.pitch_deg = read_number(*it, "pitch", p, -90.0, 90.0, 0.0);
  return v;
}

}  // namespace plushie::params
