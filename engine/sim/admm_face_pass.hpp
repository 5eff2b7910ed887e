#pragma once
// The ADMM face pass over all faces, at the widest lanes the processor has (admm_face_pass.cpp): two faces
// at a time with SSE2 (the baseline), four with AVX2 (admm_faces_w4.cpp), eight with AVX-512
// (admm_faces_w8.cpp), each width a compilation unit of its own built for its instruction set and
// without fused multiply-adds, so that every width gives every face the same bits.
#include <cstdint>

#include "engine/sim/stretch_projection.hpp"

namespace plushie {

// The most faces at once that this build and processor allow, up to `limit` (8, 4 or 2).
int face_lanes_for(int limit);

// Faces [0, nf) `lanes` at a time (face_lanes_for), split over the threads in fixed grains: the z- and
// u-updates when update_multipliers, each corner's shares of the next right-hand side (and of the force
// imbalance when with_force); returns the primal sums, added in face order.
FaceSums face_pass(const FaceData& fd, int32_t nf, int lanes, bool update_multipliers, bool with_force);

// The wide widths' ranges (x86-64 only; the dispatch calls them only where the processor has them).
void face_range_w4(const FaceData& fd, int32_t begin, int32_t end, bool update_multipliers, bool with_force, FaceSums& acc);
void face_range_w8(const FaceData& fd, int32_t begin, int32_t end, bool update_multipliers, bool with_force, FaceSums& acc);

}  // namespace plushie
