#pragma once
// Lines the sewer must see on a piece that are not seams (docs/interface.md "marks"): where each thin part
// is attached to the body, read off its attachments (Model::attachments) in the body pieces' own (u, v).
// pattern.json lists them; the printed pieces draw them (engine/print).
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/model.hpp"
#include "engine/geom/polyline.hpp"

namespace plushie {

struct Mark {
  int32_t patch = -1;          // the piece it is drawn on
  std::string kind = "attach";
  std::string part;            // the part attached there
  Polyline2 points;            // (u, v) cm on that piece, along the part's base
};

// One mark per stretch of a part's base on one body piece (a base across a seam gives one on each side),
// the points in the base's order. Attachments whose triangle is no triangle of another part's pieces
// are skipped.
std::vector<Mark> attachment_marks(const Model& model);

}  // namespace plushie
