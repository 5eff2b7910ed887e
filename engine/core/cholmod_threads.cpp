#include "engine/core/cholmod_threads.hpp"

#include <SuiteSparse_config.h>
#include <dlfcn.h>

#include <cstdlib>
#include <cstring>
#include <mutex>

#include "engine/core/huge_pages.hpp"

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

// CHOLMOD's factor of a 200k-vertex pattern is over 100 MB, allocated afresh at each analysis: on 4 KiB
// pages its first touch costs a page fault per page (see huge_pages.hpp). Its large blocks come from
// huge pages instead; free() releases both kinds.
void* huge_malloc(size_t bytes) { return bytes < kHugePage ? std::malloc(bytes) : allocate_huge(bytes); }

void* huge_calloc(size_t count, size_t size) {
  if (size != 0 && count > static_cast<size_t>(-1) / size) return nullptr;
  if (count * size < kHugePage) return std::calloc(count, size);
  void* p = huge_malloc(count * size);
  if (p) std::memset(p, 0, count * size);
  return p;
}

void install_cholmod_allocator() {
  static std::once_flag once;
  std::call_once(once, [] {
    SuiteSparse_config.malloc_func = huge_malloc;
    SuiteSparse_config.calloc_func = huge_calloc;
  });
}

}  // namespace

CholmodGuard::CholmodGuard() : lock_(cholmod_mutex()) {
  install_cholmod_allocator();
  keep_openmp_serial_on_this_thread();
}

}  // namespace plushie
