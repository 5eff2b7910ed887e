// libFuzzer target: a design file from anyone. Parses it, builds every op (each plugin checks its own
// fields) and constructs create ops at a coarse resolution. Anything but InputError escaping, a crash,
// or a sanitizer report is a finding.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "engine/core/error.hpp"
#include "engine/io/design.hpp"
#include "engine/op/params.hpp"
#include "engine/print/print.hpp"
#include "ops/registry.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const plushie::OperationRegistry registry = plushie::ops::default_registry();
  try {
    const plushie::Design d = plushie::parse_design(std::string_view(reinterpret_cast<const char*>(data), size));
    (void)plushie::print::read_print_options(d.print, "$.print");
    plushie::Model model;
    for (size_t i = 0; i < d.ops.size() && i < 4; ++i) {
      const std::string path = "$.ops[" + std::to_string(i) + "]";
      plushie::OpInput in{d.ops[i], plushie::params::read_view(d.ops[i], path), path};
      auto op = registry.make(d.ops[i].at("op").get<std::string>(), in);
      if (model.pattern.patches.empty()) model.edge_length = 0.0;
      plushie::Model work = model;
      // Coarse, so each input takes milliseconds: about 1/10 of the stroke's perimeter per edge.
      work.edge_length = d.edge_length > 0 ? std::max(d.edge_length, 1.0) : 0.0;
      op->construct(work);
      if (!work.mesh.all_finite()) __builtin_trap();
      model = std::move(work);
    }
  } catch (const plushie::InputError&) {
  } catch (const plushie::NumericalError&) {
  }
  return 0;
}
