#pragma once
// CHOLMOD (libsuitesparse-dev) serves the ADMM solver and the pattern relaxer, on whatever thread runs them. Debian builds it with
// OpenMP, and its parallel regions would compete with TBB's workers for the same cores and, uninstrumented,
// make ThreadSanitizer report races inside libgomp. Call this before the first CHOLMOD call: every OpenMP
// region then runs on the calling thread.
#include <mutex>

namespace plushie {

void keep_cholmod_on_calling_thread();

// The serial OpenBLAS under CHOLMOD keeps global buffers without locks: two threads inside CHOLMOD at once
// corrupt each other's factorizations (seen as "matrix not positive definite" when create's relaxer was
// factored beside the solver). Every CHOLMOD call holds this lock.
std::mutex& cholmod_mutex();

}  // namespace plushie
