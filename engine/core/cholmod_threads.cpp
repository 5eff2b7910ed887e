#include "engine/core/cholmod_threads.hpp"

#include <dlfcn.h>

namespace plushie {

namespace {

std::mutex& cholmod_mutex() {
  static std::mutex m;
  return m;
}

void keep_openmp_serial_on_this_thread() {
  thread_local bool done = false;
  if (done) return;
  done = true;
  // Looked up at run time: libgomp is there only as CHOLMOD's dependency.
  using SetLevels = void (*)(int);
  static const auto set = reinterpret_cast<SetLevels>(dlsym(RTLD_DEFAULT, "omp_set_max_active_levels"));
  if (set) set(0);
}

}  // namespace

CholmodGuard::CholmodGuard() : lock_(cholmod_mutex()) { keep_openmp_serial_on_this_thread(); }

}  // namespace plushie
