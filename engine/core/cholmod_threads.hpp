#pragma once
// CHOLMOD (libsuitesparse-dev) serves the ADMM solver and the pattern relaxer, on whatever thread runs them.
// Two things make it unsafe to call as it comes:
// - Debian builds it with OpenMP, and its parallel regions would compete with TBB's workers for the same
//   cores and, uninstrumented, make ThreadSanitizer report races inside libgomp. OpenMP's limit on active
//   levels is a setting of each thread, so every thread that calls CHOLMOD sets it to 0 (serial) first.
// - The serial OpenBLAS under it keeps global buffers without locks: two threads inside CHOLMOD at once
//   corrupt each other's factorizations (seen as "matrix not positive definite" when create's relaxer was
//   factored beside the solver). Calls are serialized by one lock.
// Hold a CholmodGuard around every CHOLMOD call (factorization, solve).
#include <mutex>

namespace plushie {

class CholmodGuard {
 public:
  CholmodGuard();
  CholmodGuard(const CholmodGuard&) = delete;
  CholmodGuard& operator=(const CholmodGuard&) = delete;

 private:
  std::lock_guard<std::mutex> lock_;
};

}  // namespace plushie
