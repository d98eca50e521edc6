// A guard against a use-after-free in Mesa's llvmpipe (22.3, Debian 12's
// libosmesa6, and the same code in later releases): a fence is signalled by
// each rasteriser thread under the fence's mutex (count++, broadcast,
// unlock), but the context's thread reads the count without that mutex
// (lp_fence_signalled, when it looks for a free scene or finishes a fence)
// and, once the count is full, may drop the last reference and free the
// fence while a rasteriser thread is still between its count++ and its
// unlock. That thread then writes into freed memory: glibc's heap is
// corrupted and the process dies later in an unrelated malloc. Seen as a
// rare SIGSEGV in calloc under Mesa (about one fisheye run in 50 on a busy
// 2-core machine), and found by ThreadSanitizer as the fence's
// pthread_mutex_destroy racing the rasteriser's unlock
// (docs/reliability.md).
//
// The guard: every mutex that Mesa destroys is first taken and released, so
// that whoever still holds it has finished with it (its unlock is the last
// thing a signaller does to the fence) before it is destroyed and freed.
// The executable's pthread_mutex_destroy interposes glibc's for every
// library (the dynamic linker looks in the executable first); calls from
// elsewhere go straight through.
#include <dlfcn.h>
#include <errno.h>
#include <pthread.h>
#include <time.h>

#include <cstring>

namespace {

using MutexDestroy = int (*)(pthread_mutex_t*);

MutexDestroy RealMutexDestroy() {
  static const MutexDestroy real = reinterpret_cast<MutexDestroy>(dlsym(RTLD_NEXT, "pthread_mutex_destroy"));
  return real;
}

bool CalledFromMesa(const void* caller) {
  Dl_info info;
  return dladdr(caller, &info) != 0 && info.dli_fname != nullptr && std::strstr(info.dli_fname, "libOSMesa") != nullptr;
}

}  // namespace

namespace trail::render::detail {

// Called by GlContext, so that every program that renders links the guard.
bool MesaFenceGuardLinked() { return true; }

int DestroyOnceReleased(pthread_mutex_t* mutex) {
  int taken = pthread_mutex_trylock(mutex);
  if (taken == EBUSY) {
    // Held (by a rasteriser thread finishing its signal): wait for it, but
    // never forever (a mutex destroyed by its own holder).
    timespec until{};
    clock_gettime(CLOCK_REALTIME, &until);
    until.tv_sec += 2;
    taken = pthread_mutex_timedlock(mutex, &until);
  }
  if (taken == 0) pthread_mutex_unlock(mutex);
  const MutexDestroy real = RealMutexDestroy();
  return real ? real(mutex) : 0;
}

}  // namespace trail::render::detail

extern "C" int pthread_mutex_destroy(pthread_mutex_t* mutex) {
  if (CalledFromMesa(__builtin_return_address(0))) return trail::render::detail::DestroyOnceReleased(mutex);
  const MutexDestroy real = RealMutexDestroy();
  return real ? real(mutex) : 0;
}
