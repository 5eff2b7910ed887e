#pragma once
// Repair of an outline that a fit step moved: moves along converging normals overshoot at concave parts
// and tips, so the moved outline may cross itself (swallowtails) or pinch to slivers no fabric can follow.
// Clipper (libpolyclipping) works out the region; it is the only translation unit that includes it
// outside the print code.
#include "engine/geom/polyline.hpp"

namespace plushie {

// The region the closed outline winds around (nonzero winding: a swallowtail's loop joins the region it
// overlaps), with parts and cracks narrower than `width` removed (an opening and a closing by width / 2,
// round joins), as its largest simple counter-clockwise outline. Empty when no part is that wide.
Polyline2 repair_outline(const Polyline2& moved, double width);

}  // namespace plushie
