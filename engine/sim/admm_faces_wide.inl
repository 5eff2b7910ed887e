// One wide width of the face pass, included by admm_faces_w4.cpp and admm_faces_w8.cpp inside a named
// namespace within an anonymous one, after each defines `Vec` (GCC's vector of kWidth doubles) and
// wide_sqrt / wide_max0 (its instruction set's square root and max(v, 0), which give std::sqrt's and
// std::max(0.0, v)'s bits lane by lane). Every other operation is written lane by lane.
template <class V>
struct Lanes;

#include "engine/sim/admm_lanes_scalar.inl"

template <>
struct Lanes<Vec> {
  using Mask = decltype(Vec{} > Vec{});
  static constexpr int n = kWidth;
  static Vec splat(double v) {
    Vec r{};
    for (int i = 0; i < n; ++i) r[i] = v;
    return r;
  }
  // p: face f's value; stride: to the same value of face f + 1.
  static Vec load(const double* p, std::size_t stride) {
    Vec r{};
    for (int i = 0; i < n; ++i) r[i] = p[i * stride];
    return r;
  }
  static Vec gather(const double* const p[n]) {
    Vec r{};
    for (int i = 0; i < n; ++i) r[i] = *p[i];
    return r;
  }
  static void store(double* p, std::size_t stride, Vec v) {
    for (int i = 0; i < n; ++i) p[i * stride] = v[i];
  }
  static double get(Vec v, int i) { return v[i]; }
  static Vec sqrt(Vec v) { return wide_sqrt(v); }
  static Vec max0(Vec v) { return wide_max0(v); }
  static Vec select(Mask m, Vec a, Vec b) {
    return reinterpret_cast<Vec>((reinterpret_cast<Mask>(a) & m) | (reinterpret_cast<Mask>(b) & ~m));
  }
};

#include "engine/sim/admm_faces.inl"
