#pragma once
// CHOLMOD (libsuitesparse-dev) serves the ADMM solver and the pattern relaxer, on whatever thread runs them.
// Two things make it unsafe to call as it comes:
// - Debian builds it with OpenMP, and its parallel regions would compete with TBB's workers for the same
//   cores and, uninstrumented, make ThreadSanitizer report races inside libgomp. OpenMP's limit on active
//   levels is a setting of each thread, so every thread that calls CHOLMOD sets it to 0 (serial) first.
// - The serial OpenBLAS under it keeps global buffers without locks: two threads inside its BLAS calls at
//   once corrupt each other's factorizations (seen as "matrix not positive definite" when create's
//   relaxer was factored beside the solver). Only supernodal factors call BLAS (their numeric
//   factorization and their solves); simplicial ones are CHOLMOD's own loops over its own, per-solver
//   cholmod_common. So supernodal calls are serialized by one lock and simplicial calls take none: two
//   small operations at once (a part's two candidates) do not wait for each other.
// Hold a CholmodGuard around every CHOLMOD call (analysis, factorization, solve), saying whether the
// factor is supernodal.
//
// What the lock costs is counted: the time threads spent waiting for it (only when it was taken), so a
// benchmark of two operations at once tells the lock apart from core sharing.
#include <cstdint>
#include <mutex>

namespace plushie {

class CholmodGuard {
 public:
  explicit CholmodGuard(bool supernodal);
  CholmodGuard(const CholmodGuard&) = delete;
  CholmodGuard& operator=(const CholmodGuard&) = delete;

 private:
  std::unique_lock<std::mutex> lock_;
};

// Since the program started: nanoseconds all threads waited for CHOLMOD's lock, how many of its takings
// had to wait, how many times it was taken (supernodal calls), and all guarded calls.
struct CholmodWaits {
  int64_t nanoseconds = 0, waits = 0, locks = 0, calls = 0;
};
CholmodWaits cholmod_waits();

}  // namespace plushie
