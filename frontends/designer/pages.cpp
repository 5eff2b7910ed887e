#include "frontends/designer/pages.hpp"

#include <cmath>

#include "engine/core/error.hpp"

namespace plushie::designer {

nlohmann::json place_piece(const DocState& state, const print::PrintJob& job, int page, int item,
                           const Eigen::Vector2d& delta) {
  if (page < 0 || page >= static_cast<int>(job.layout.pages.size()))
    throw InputError("there is no page " + std::to_string(page + 1));
  const print::Page& pg = job.layout.pages[page];
  if (pg.tile) throw InputError("this piece is tiled over several pages; only pieces that fit a page can be moved");
  if (item < 0 || item >= static_cast<int>(pg.items.size())) throw InputError("there is no such piece on that page");
  const print::Placement& placed = pg.items[item];
  const print::Piece& piece = job.pieces[placed.piece];
  Eigen::Vector2d at = placed.offset + delta;
  // The 2D view shows the pages side by side, 2 cm apart: a drop past the right edge is on a later page.
  const double stride = job.layout.format.width + 2.0;
  const int shift = static_cast<int>(std::floor(at.x() / stride));
  at.x() -= shift * stride;
  const int target = page + shift;
  if (target < 0) throw InputError("there is no page before the first");
  nlohmann::json pr = state.design.print.is_null() ? nlohmann::json::object() : state.design.print;
  nlohmann::json kept = nlohmann::json::array();
  for (const auto& p : pr.value("positions", nlohmann::json::array()))
    if (!(p.is_object() && p.value("patch", -1) == piece.patch_id)) kept.push_back(p);
  kept.push_back({{"patch", piece.patch_id}, {"page", target}, {"x", std::round(at.x() * 100) / 100},
                  {"y", std::round(at.y() * 100) / 100}, {"rotate", placed.rotation}});
  pr["positions"] = kept;
  print::make_print_job(*state.model, print::read_print_options(pr, "$.print"), "design");  // throws if refused
  return pr;
}

}  // namespace plushie::designer
