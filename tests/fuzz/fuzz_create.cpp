// libFuzzer target: the create operation on arbitrary strokes. The bytes are read as pairs of floats
// (x, y); the stroke is cleaned, meshed at a coarse resolution, inflated for a few cycles and fitted
// once. Findings: crashes, sanitizer reports, non-finite positions, invalid patches.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "engine/core/error.hpp"
#include "engine/sim/paper_cycle.hpp"
#include "ops/create/create.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  plushie::Polyline2 stroke;
  for (size_t off = 0; off + 8 <= size && stroke.size() < 4000; off += 8) {
    float xy[2];
    std::memcpy(xy, data + off, 8);
    if (!std::isfinite(xy[0]) || !std::isfinite(xy[1]) || std::abs(xy[0]) > 1e4f || std::abs(xy[1]) > 1e4f)
      return 0;  // the design loader refuses these before create sees them
    stroke.emplace_back(xy[0], xy[1]);
  }
  try {
    plushie::ops::CreateOperation op(stroke, plushie::View{});
    plushie::Model m;
    double lo = 1e30, hi = -1e30;
    for (const auto& p : op.silhouette()) {
      lo = std::min({lo, p.x(), p.y()});
      hi = std::max({hi, p.x(), p.y()});
    }
    m.edge_length = std::max((hi - lo) / 12.0, 1e-3);
    op.construct(m);
    plushie::PaperCycleSolver solver;
    solver.reset(m.mesh);
    solver.run(m.mesh, 40);
    if (!m.mesh.all_finite()) __builtin_trap();
    op.fit(m);
    for (const auto& p : m.pattern.patches)
      if (!p.validity_problem().empty()) __builtin_trap();
  } catch (const plushie::InputError&) {
  } catch (const plushie::NumericalError&) {
  }
  return 0;
}
