// ADMM's face pass eight faces at a time (AVX-512F): half the instructions of four and twice the registers
// (no spills). admm_faces.inl compiled for AVX-512 in this unit alone (engine/CMakeLists.txt: -mavx512f
// -ffp-contract=off: AVX-512 has fused multiply-adds, which would change the bits). Everything it defines
// is in an anonymous namespace but the entry point, so none of its AVX-512 code can stand in for a
// baseline function at link time; the dispatch (admm_face_pass.cpp) calls it only where the processor has
// AVX-512F. Reads and writes what admm_face_pass.cpp says, with the same bits per face.
#include "engine/sim/admm_face_pass.hpp"

#if defined(__x86_64__)
#include <immintrin.h>

namespace plushie {

namespace {
namespace w8 {  // named: the baseline's face_range in plushie stays out of its lookups

using Vec8 = double __attribute__((vector_size(64)));

template <class V>
struct Lanes;

#include "engine/sim/admm_lanes_scalar.inl"

template <>
struct Lanes<Vec8> {
  using Mask = decltype(Vec8{} > Vec8{});
  static constexpr int n = 8;
  static Vec8 splat(double v) { return Vec8{v, v, v, v, v, v, v, v}; }
  static Vec8 load(const double* p, std::size_t s) {
    return Vec8{p[0], p[s], p[2 * s], p[3 * s], p[4 * s], p[5 * s], p[6 * s], p[7 * s]};
  }
  static Vec8 gather(const double* const p[8]) { return Vec8{*p[0], *p[1], *p[2], *p[3], *p[4], *p[5], *p[6], *p[7]}; }
  static void store(double* p, std::size_t s, Vec8 v) {
    for (int i = 0; i < 8; ++i) p[i * s] = v[i];
  }
  static double get(Vec8 v, int i) { return v[i]; }
#if defined(__clang__)
  static Vec8 sqrt(Vec8 v) { return _mm512_sqrt_pd(v); }
  static Vec8 max0(Vec8 v) { return _mm512_max_pd(v, _mm512_setzero_pd()); }
#else
  // GCC's builtins with a defined pass-through (its intrinsics pass an uninitialized vector).
  static Vec8 sqrt(Vec8 v) { return __builtin_ia32_sqrtpd512_mask(v, Vec8{}, static_cast<__mmask8>(-1), _MM_FROUND_CUR_DIRECTION); }
  static Vec8 max0(Vec8 v) { return __builtin_ia32_maxpd512_mask(v, Vec8{}, Vec8{}, static_cast<__mmask8>(-1), _MM_FROUND_CUR_DIRECTION); }
#endif
  static Vec8 select(Mask m, Vec8 a, Vec8 b) {
    return reinterpret_cast<Vec8>((reinterpret_cast<Mask>(a) & m) | (reinterpret_cast<Mask>(b) & ~m));
  }
};

#include "engine/sim/admm_faces.inl"

}  // namespace w8
}  // namespace

void face_range_w8(const FaceData& fd, int32_t begin, int32_t end, bool update_multipliers, bool with_force, FaceSums& acc) {
  w8::face_range<w8::Vec8>(fd, begin, end, update_multipliers, with_force, acc);
}

}  // namespace plushie

#else  // no AVX-512 on this architecture: face_lanes_for never picks eight lanes

namespace plushie {
void face_range_w8(const FaceData&, int32_t, int32_t, bool, bool, FaceSums&) { __builtin_trap(); }
}  // namespace plushie

#endif
