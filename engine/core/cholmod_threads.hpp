#pragma once
// CHOLMOD (libsuitesparse-dev) serves the ADMM solver and the pattern relaxer. Debian builds it with
// OpenMP, and its parallel regions would compete with TBB's workers for the same cores and, uninstrumented,
// make ThreadSanitizer report races inside libgomp. Call this before the first CHOLMOD call: every OpenMP
// region then runs on the calling thread.
namespace plushie {

void keep_cholmod_on_calling_thread();

}  // namespace plushie
