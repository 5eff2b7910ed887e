#pragma once
// A model created from one of the hand-drawn strokes (hand_drawn.hpp), stuffed and fitted: what the edit
// operations' tests (cut, part) start from.
#include <doctest/doctest.h>

#include <algorithm>
#include <string>

#include "engine/op/runner.hpp"
#include "ops/create/create.hpp"
#include "support/hand_drawn.hpp"

namespace plushie::test {

// vertices: about that many cloth vertices; 0 for create's own choice (about 1,500).
inline Model created(const std::string& shape, double vertices = 0.0) {
  const auto shapes = hand_drawn_shapes();
  const auto it = std::find_if(shapes.begin(), shapes.end(), [&](const auto& s) { return s.name == shape; });
  REQUIRE(it != shapes.end());
  const Polyline2 stroke = hand_drawn(*it);
  Model m;
  if (vertices > 0) m.edge_length = edge_length_for(stroke, vertices);
  ops::CreateOperation op(stroke, View{});
  REQUIRE(run_operation(m, op, {}).converged);
  return m;
}

// Every rule of docs/interface.md that a model's own state shows.
inline void check_outputs(const Model& m) {
  CHECK(m.validity_problem() == "");
  CHECK(m.mesh.max_stretch() <= 0.03 + 1e-6);
  CHECK(m.pattern.max_seam_mismatch() <= 0.01);
  CHECK(m.mesh.all_finite());
  CHECK(m.mesh.volume() > 0);
}

}  // namespace plushie::test
