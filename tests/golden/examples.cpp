// Golden hashes of the shipped examples' model.obj and pattern.json, positions rounded to 1e-4 cm: a
// change that moves any result of create's fit or of the solver shows up here. Blessed for the GCC
// Release build on x86-64 (tests/CMakeLists.txt); elsewhere skipped. The examples are small enough for
// CHOLMOD's simplicial factor (no BLAS) and the engine's own kernels give the same bits at every SIMD
// width and thread count, so the outputs do not depend on the x86-64 processor; the rounding absorbs a
// last-bit difference of the C library's functions except at a rounding boundary, where a machine that
// shows one re-blesses and says so.
// A change that moves a hash says so in its commit and why; re-bless with
//   PLUSHIE_BLESS_GOLDEN=1 build/tests/plushie_tests -tc='the shipped examples*'
// which rewrites tests/golden/examples.hashes.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "engine/io/design.hpp"
#include "engine/io/export.hpp"
#include "ops/registry.hpp"
#include "support/fixtures.hpp"
#include "support/skip.hpp"

using namespace plushie;

namespace {

#if defined(PLUSHIE_GOLDEN_BUILD)
constexpr bool kGoldenBuild = true;
#else
constexpr bool kGoldenBuild = false;
#endif

int64_t rounded(double v) { return std::llround(v * 1e4); }

uint64_t fnv1a(const std::string& s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

// model.obj with every vertex position rounded to 1e-4 cm.
std::string rounded_obj(const std::string& obj) {
  std::istringstream in(obj);
  std::ostringstream out;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("v ", 0) == 0) {
      std::istringstream v(line.substr(2));
      double x, y, z;
      v >> x >> y >> z;
      out << "v " << rounded(x) << ' ' << rounded(y) << ' ' << rounded(z) << '\n';
    } else {
      out << line << '\n';
    }
  }
  return out.str();
}

// pattern.json with every pattern position rounded to 1e-4 cm.
std::string rounded_pattern(const std::string& text) {
  nlohmann::json j = nlohmann::json::parse(text);
  for (auto& p : j["patches"])
    for (auto& uv : p["vertices"])
      for (auto& c : uv) c = rounded(c.get<double>());
  return j.dump();
}

std::string hash_text(uint64_t h) {
  std::ostringstream s;
  s << std::hex << h;
  return s.str();
}

const char* const kExamples[] = {"bear", "fish", "star", "bear-sits", "fish-flat-belly", "bear-cub", "bunny", "bear-cub-big-ear", "egg-wider"};
const std::string kHashFile = test::source_path("tests/golden/examples.hashes");

}  // namespace

TEST_CASE("the shipped examples give the blessed model.obj and pattern.json, positions rounded to 1e-4 cm" *
          PLUSHIE_SKIP_UNLESS(kGoldenBuild, "the golden hashes are blessed for the GCC Release build")) {
  const OperationRegistry reg = ops::default_registry();
  std::map<std::string, std::string> blessed;
  {
    std::ifstream in(kHashFile);
    for (std::string line; std::getline(in, line);) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream fields(line);
      std::string name, obj, pattern;
      if (fields >> name >> obj >> pattern) blessed[name] = obj + " " + pattern;
    }
  }
  std::map<std::string, std::string> now;
  for (const char* name : kExamples) {
    CAPTURE(name);
    const Design d = load_design_file(test::source_path(std::string("examples/") + name + ".json"));
    const Replay r = replay_design(d, reg, {});
    CHECK(r.model.validity_problem() == "");
    now[name] = hash_text(fnv1a(rounded_obj(model_obj(r.model)))) + " " +
                hash_text(fnv1a(rounded_pattern(pattern_json(r.model))));
  }
  if (std::getenv("PLUSHIE_BLESS_GOLDEN")) {
    std::ofstream out(kHashFile, std::ios::trunc);
    out << "# example  model.obj-hash  pattern.json-hash   (tests/golden/examples.cpp says how to re-bless)\n";
    for (const auto& [name, h] : now) out << name << ' ' << h << '\n';
    MESSAGE("blessed " << kHashFile);
    return;
  }
  for (const auto& entry : now) {
    const std::string& name = entry.first;  // not a structured binding: clang 14 cannot capture one
    CAPTURE(name);
    CHECK(blessed[name] == entry.second);
  }
}
