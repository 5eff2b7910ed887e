#pragma once
// Frame timing: the clock the window's frames are measured with, and the --frame-stats file that sums
// them up (docs/performance.md).
#include <chrono>
#include <string>
#include <vector>

#include "frontends/glfw/app.hpp"

namespace plushie::gui {

using Clock = std::chrono::steady_clock;

// Milliseconds from t0 to now.
double ms_since(Clock::time_point t0);

// The value at quantile q (0 to 1) of v, the nearest rank; 0 for no values.
double percentile(std::vector<double> v, double q);

// The frame times recorded on `a` as JSON, split into frames drawn while an operation ran and idle ones;
// vertices: the largest cloth mesh drawn.
void write_frame_stats(const App& a, const std::string& path, int vertices);

}  // namespace plushie::gui
