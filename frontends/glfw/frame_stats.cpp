// Frame timing and the --frame-stats summary: mean, median, 95th percentile and maximum per kind of
// frame time, while solving and idle.
#include "frontends/glfw/frame_stats.hpp"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>

namespace plushie::gui {

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

void write_frame_stats(const App& a, const std::string& path, int vertices) {
  auto obj = [](const std::vector<double>& v) {
    const double mean = v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / v.size();
    return nlohmann::json{{"frames", v.size()}, {"mean_ms", mean}, {"p50_ms", percentile(v, 0.5)},
                          {"p95_ms", percentile(v, 0.95)}, {"max_ms", v.empty() ? 0.0 : *std::max_element(v.begin(), v.end())}};
  };
  auto split_by = [&](const std::vector<double>& all, const std::vector<bool>& mask, bool value) {
    std::vector<double> v;
    for (size_t i = 0; i < all.size() && i < mask.size(); ++i)
      if (mask[i] == value) v.push_back(all[i]);
    return obj(v);
  };
  auto split = [&](const std::vector<double>& all, bool busy) { return split_by(all, a.frame_busy, busy); };
  const nlohmann::json stats = {
      {"cloth_vertices", vertices},
      {"subdivision_level", a.shown_level},
      {"display_triangles", a.shown_triangles},
      {"while_solving", {{"frame", split(a.frame_ms, true)}, {"window_thread_work", split(a.work_ms, true)},
                         {"window_logic", split(a.logic_ms, true)}}},
      {"idle", {{"frame", split(a.frame_ms, false)}, {"window_thread_work", split(a.work_ms, false)},
                {"window_logic", split(a.logic_ms, false)}}},
      // Frames while a seam is pulled live (the mouse held, the model following).
      {"while_pulling", {{"frame", split_by(a.frame_ms, a.frame_pulling, true)},
                         {"window_thread_work", split_by(a.work_ms, a.frame_pulling, true)},
                         {"window_logic", split_by(a.logic_ms, a.frame_pulling, true)}}}};
  std::ofstream(path) << stats.dump(2) << '\n';
}

}  // namespace plushie::gui
