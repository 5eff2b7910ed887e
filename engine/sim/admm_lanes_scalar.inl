// One face at a time, as a double: the face pass's remainder after the last full group of lanes.
// Included into each namespace that compiles admm_faces.inl (stretch_projection.hpp for the baseline,
// admm_faces_w4.cpp and admm_faces_w8.cpp inside their anonymous namespaces), so that no compilation unit
// built for a wider instruction set defines a function another unit could link to. It calls no inline
// function of a header for that reason: max(0, v) is written out as std::max(0.0, v) computes it (0 for
// NaN and for -0).
template <>
struct Lanes<double> {
  static constexpr int n = 1;
  static double splat(double v) { return v; }
  static double load(const double* p, std::size_t) { return *p; }
  static double gather(const double* const p[1]) { return *p[0]; }
  static void store(double* p, std::size_t, double v) { *p = v; }
  static double get(double v, int) { return v; }
  static double sqrt(double v) { return __builtin_sqrt(v); }
  static double max0(double v) { return 0.0 < v ? v : 0.0; }
  static double select(bool m, double a, double b) { return m ? a : b; }
};
