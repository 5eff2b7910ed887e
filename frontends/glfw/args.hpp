#pragma once
// plushie-gui's command line: the options (Args), their usage text and their parsing.
#include <string>

namespace plushie::gui {

struct Args {
  std::string design, replay, screenshot, save, export_dir, frame_stats, recovery;
  double edge_length = 0.0;
  int samples = -1;  // multisampling: -1 chooses (4, none on a software renderer)
  int width = 1280, height = 720;
  bool size_given = false;
};

inline constexpr const char* kUsage =
    "usage: plushie-gui [DESIGN.json] [--replay EVENTS.json] [--screenshot OUT.png] [--save OUT.json]\n"
    "                   [--export DIR] [--frame-stats OUT.json] [--size WxH] [--recovery FILE]\n"
    "                   [--edge-length CM] [--samples N]\n";

// Fills `a` from argv; false after --help (the usage printed: exit now). Throws std::runtime_error
// naming a bad option or value.
bool parse_args(int argc, char** argv, Args& a);

}  // namespace plushie::gui
