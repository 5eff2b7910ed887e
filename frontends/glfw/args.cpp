// Parsing plushie-gui's options: a malformed one stops the program (exit code 2) before a window opens.
#include "frontends/glfw/args.hpp"

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <stdexcept>

namespace plushie::gui {

bool parse_args(int argc, char** argv, Args& a) {
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    auto value = [&](std::string& out) {
      if (i + 1 >= argc) throw std::runtime_error(s + " needs a value");
      out = argv[++i];
    };
    if (s == "--help" || s == "-h") {
      std::cout << kUsage;
      return false;
    } else if (s == "--replay") value(a.replay);
    else if (s == "--screenshot") value(a.screenshot);
    else if (s == "--save") value(a.save);
    else if (s == "--export") value(a.export_dir);
    else if (s == "--frame-stats") value(a.frame_stats);
    else if (s == "--recovery") value(a.recovery);
    else if (s == "--edge-length") {
      std::string v;
      value(v);
      char* end = nullptr;
      a.edge_length = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end || !(a.edge_length >= 0.01 && a.edge_length <= 100))
        throw std::runtime_error("--edge-length needs a length in cm from 0.01 to 100, not \"" + v + "\"");
    }
    else if (s == "--samples") {
      std::string v;
      value(v);
      char* end = nullptr;
      const long n = std::strtol(v.c_str(), &end, 10);
      if (end == v.c_str() || *end || n < 0 || n > 16)
        throw std::runtime_error("--samples needs a number of samples per pixel from 0 to 16, not \"" + v + "\"");
      a.samples = static_cast<int>(n);
    }
    else if (s == "--size") {
      std::string v;
      value(v);
      if (std::sscanf(v.c_str(), "%dx%d", &a.width, &a.height) != 2 || a.width < 64 || a.height < 64 || a.width > 8192 ||
          a.height > 8192)
        throw std::runtime_error("--size needs WxH in pixels, 64 to 8192, not \"" + v + "\"");
      a.size_given = true;
    } else if (!s.empty() && s[0] == '-') throw std::runtime_error("unknown option " + s);
    else if (a.design.empty()) a.design = s;
    else throw std::runtime_error("more than one design file given");
  }
  return true;
}

}  // namespace plushie::gui
