#pragma once
// Arranging the printable pages by hand (the 2D view's page mode): a piece dragged on a page becomes a
// manual position in the design's print options (docs/design-file.md, "print.positions"), so `plushie
// print` lays it out the same way.
#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "engine/print/print.hpp"
#include "frontends/designer/document.hpp"

namespace plushie::designer {

// The design's print options with piece `item` of page `page` of `job` moved by `delta` (page cm, y
// down) and kept there: page and top-left corner of its turned cut box, its rotation. A drop beyond the
// page's right edge lands on the next page. Checked by laying the pattern out again; throws InputError
// saying why when the layout refuses it (outside the printable area, over another piece or the test
// square) or when the piece is a tile of a piece larger than a page.
nlohmann::json place_piece(const DocState& state, const print::PrintJob& job, int page, int item,
                           const Eigen::Vector2d& delta);

}  // namespace plushie::designer
