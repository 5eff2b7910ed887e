// libFuzzer target: the design file's "print" object from anyone. Reads the options, lays out a fixed
// small pattern with them and draws the PDF and the SVG sheet. Anything but InputError escaping, a crash,
// or a sanitizer report is a finding; so is a packed piece outside the printable area.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <numbers>

#include "engine/core/error.hpp"
#include "engine/print/print.hpp"
#include "ops/create/create.hpp"

namespace {
const plushie::Model& pattern() {
  static const plushie::Model m = [] {
    plushie::Polyline2 circle;
    for (int i = 0; i < 48; ++i) {
      const double a = 2 * std::numbers::pi * i / 48;
      circle.emplace_back(3.0 * std::cos(a), 3.0 * std::sin(a));
    }
    plushie::Model model;
    model.edge_length = 0.8;
    plushie::ops::CreateOperation op(circle, plushie::View{});
    op.construct(model);
    return model;
  }();
  return m;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const nlohmann::json j = nlohmann::json::parse(data, data + size, nullptr, false);
  if (j.is_discarded()) return 0;
  try {
    const plushie::print::PrintOptions o = plushie::print::read_print_options(j, "$.print");
    const plushie::print::PrintJob job = plushie::print::make_print_job(pattern(), o, "fuzz");
    for (const auto& page : job.layout.pages)
      for (const auto& pl : page.items)
        if (!pl.clip && !job.layout.content.contains(plushie::print::placed_box(job.pieces[pl.piece], pl)))
          __builtin_trap();
    (void)plushie::print::render_pdf(job);
    (void)plushie::print::render_sheet_svg(job);
  } catch (const plushie::InputError&) {
  }
  return 0;
}
