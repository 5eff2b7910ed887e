// libFuzzer target: hostile strokes through the path a user's stroke takes. The bytes are read as pairs
// of floats (x, y) and become a create op's JSON; run_design_op builds it from the registry and runs it
// through the operation graph with the default solver (ADMM), coarse (about 12 edges across the stroke)
// and with the solver's iterations bounded so that an input takes a fraction of a second. The runner
// checks the model's invariants after every construct and fit (this build turns the check on).
// Findings: crashes, sanitizer reports, a broken invariant (std::logic_error), non-finite positions.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <nlohmann/json.hpp>

#include "engine/core/error.hpp"
#include "engine/io/design.hpp"
#include "ops/registry.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const plushie::OperationRegistry registry = plushie::ops::default_registry();
  nlohmann::json stroke = nlohmann::json::array();
  double x0 = 1e30, x1 = -1e30, y0 = 1e30, y1 = -1e30;
  for (size_t off = 0; off + 8 <= size && stroke.size() < 4000; off += 8) {
    float xy[2];
    std::memcpy(xy, data + off, 8);
    if (!std::isfinite(xy[0]) || !std::isfinite(xy[1])) return 0;  // JSON has no such numbers
    stroke.push_back({xy[0], xy[1]});
    x0 = std::min(x0, double(xy[0]));
    x1 = std::max(x1, double(xy[0]));
    y0 = std::min(y0, double(xy[1]));
    y1 = std::max(y1, double(xy[1]));
  }
  const nlohmann::json op = {{"op", "create"}, {"stroke", std::move(stroke)}};
  plushie::RunOptions options;
  options.check_invariants = true;
  options.admm.max_iterations = 200;
  plushie::Model model;
  model.edge_length = std::max(std::max(x1 - x0, y1 - y0) / 12.0, 1e-3);  // about 12 edges across
  try {
    plushie::run_design_op(model, op, 0, registry, options);
    if (!model.mesh.all_finite()) __builtin_trap();
    if (!model.validity_problem().empty()) __builtin_trap();
  } catch (const plushie::InputError&) {
    if (model.mesh.num_vertices() != 0 || !model.pattern.patches.empty()) __builtin_trap();  // a refusal changes nothing
  } catch (const plushie::NumericalError&) {
    if (model.mesh.num_vertices() != 0 || !model.pattern.patches.empty()) __builtin_trap();
  }
  return 0;
}
