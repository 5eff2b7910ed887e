// ADMM's face pass four faces at a time (AVX2, without FMA): admm_faces.inl compiled for AVX2 in this unit
// alone (engine/CMakeLists.txt: -mavx2 -ffp-contract=off). Everything it defines is in an anonymous
// namespace but the entry point, so none of its AVX2 code can stand in for a baseline function at link
// time; the dispatch (admm_face_pass.cpp) calls it only where the processor has AVX2. Reads and writes
// what admm_face_pass.cpp says, with the same bits per face.
#include "engine/sim/admm_face_pass.hpp"

#if defined(__x86_64__)
#include <immintrin.h>

namespace plushie {

namespace {
namespace w4 {  // named: the baseline's face_range in plushie stays out of its lookups

using Vec4 = double __attribute__((vector_size(32)));

template <class V>
struct Lanes;

#include "engine/sim/admm_lanes_scalar.inl"

template <>
struct Lanes<Vec4> {
  using Mask = decltype(Vec4{} > Vec4{});
  static constexpr int n = 4;
  static Vec4 splat(double v) { return Vec4{v, v, v, v}; }
  static Vec4 load(const double* p, std::size_t stride) { return Vec4{p[0], p[stride], p[2 * stride], p[3 * stride]}; }
  static Vec4 gather(const double* const p[4]) { return Vec4{*p[0], *p[1], *p[2], *p[3]}; }
  static void store(double* p, std::size_t stride, Vec4 v) {
    p[0] = v[0];
    p[stride] = v[1];
    p[2 * stride] = v[2];
    p[3 * stride] = v[3];
  }
  static double get(Vec4 v, int i) { return v[i]; }
  static Vec4 sqrt(Vec4 v) { return _mm256_sqrt_pd(v); }
  static Vec4 max0(Vec4 v) { return _mm256_max_pd(v, Vec4{0.0, 0.0, 0.0, 0.0}); }
  static Vec4 select(Mask m, Vec4 a, Vec4 b) {
    return reinterpret_cast<Vec4>((reinterpret_cast<Mask>(a) & m) | (reinterpret_cast<Mask>(b) & ~m));
  }
};

#include "engine/sim/admm_faces.inl"

}  // namespace w4
}  // namespace

void face_range_w4(const FaceData& fd, int32_t begin, int32_t end, bool update_multipliers, bool with_force, FaceSums& acc) {
  w4::face_range<w4::Vec4>(fd, begin, end, update_multipliers, with_force, acc);
}

}  // namespace plushie

#else  // no AVX2 on this architecture: face_lanes_for never picks four lanes

namespace plushie {
void face_range_w4(const FaceData&, int32_t, int32_t, bool, bool, FaceSums&) { __builtin_trap(); }
}  // namespace plushie

#endif
