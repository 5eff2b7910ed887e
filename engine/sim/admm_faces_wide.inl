// One wide width of the face pass, included by admm_faces_w4.cpp and admm_faces_w8.cpp inside a named
// namespace within an anonymous one, after each defines `Vec` (GCC's vector of kWidth doubles) and
// wide_sqrt / wide_max0 (its instruction set's square root and max(v, 0), which give std::sqrt's and
// std::max(0.0, v)'s bits lane by lane). Every other operation is written lane by lane. (std::index_sequence
// is a type only: no function of a header is compiled here for the wide instruction set.)
template <class V>
struct Lanes;

#include "engine/sim/admm_lanes_scalar.inl"

template <>
struct Lanes<Vec> {
  using Mask = decltype(Vec{} > Vec{});
  static constexpr int n = kWidth;
  // Built as one initializer list, lane by lane (a loop of lane insertions compiles to slower code).
  template <std::size_t... I>
  static Vec splat_lanes(double v, std::index_sequence<I...>) {
    return Vec{(static_cast<void>(I), v)...};
  }
  template <std::size_t... I>
  static Vec load_lanes(const double* p, std::size_t stride, std::index_sequence<I...>) {
    return Vec{p[I * stride]...};
  }
  template <std::size_t... I>
  static Vec gather_lanes(const double* const p[n], std::index_sequence<I...>) {
    return Vec{*p[I]...};
  }
  static Vec splat(double v) { return splat_lanes(v, std::make_index_sequence<n>{}); }
  // p: face f's value; stride: to the same value of face f + 1.
  static Vec load(const double* p, std::size_t stride) { return load_lanes(p, stride, std::make_index_sequence<n>{}); }
  static Vec gather(const double* const p[n]) { return gather_lanes(p, std::make_index_sequence<n>{}); }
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
