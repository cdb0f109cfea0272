// TSan builds only (linked into the test executables by tests/CMakeLists.txt
// when DPNAV_SANITIZE contains "thread"): makes Debian's uninstrumented
// absl::Mutex, CondVar, Notification, BlockingCounter, Barrier and the slow
// path of absl::call_once visible to ThreadSanitizer as happens-before edges.
//
// Why: libabsl_synchronization.so is built without -fsanitize=thread, so TSan
// sees neither its locks nor its futex waits, and every absl::Mutex-guarded
// field of the server (registry, worker pool, metrics, ...) would be reported
// as a race with our own frames on top. Each function below overrides the
// library's (the executable's definition wins at dynamic link time, and the
// library's own calls go through its PLT), calls the real one found with
// dlsym(RTLD_NEXT), and tells TSan "release" before a thread gives up the
// lock or signals, "acquire" after it got it or was woken. That is exactly
// the ordering the primitive guarantees; TSan then checks our code's accesses
// against it. (No lock-order/deadlock checking for absl::Mutex; TSan still
// does that for std::mutex.) gRPC's own grpc_core::Mutex wraps absl::Mutex, so
// its locking becomes visible too.
//
// Thread-safe: the real-function pointers are resolved once, in static
// initialisation of function-local statics.
#include <dlfcn.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string_view>
#include <thread>

#include "absl/base/internal/spinlock_wait.h"
#include "absl/base/macros.h"
#include "absl/base/options.h"
#include "absl/synchronization/barrier.h"
#include "absl/synchronization/blocking_counter.h"
#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"

#if !defined(__SANITIZE_THREAD__)
#error "absl_tsan_shim.cc is only for -fsanitize=thread builds"
#endif

// The mangled names below spell Debian 12's inline namespace.
#define DPNAV_SHIM_STR2(x) #x
#define DPNAV_SHIM_STR(x) DPNAV_SHIM_STR2(x)
static_assert(std::string_view(DPNAV_SHIM_STR(ABSL_OPTION_INLINE_NAMESPACE_NAME)) == "debian3",
              "absl_tsan_shim.cc: update the mangled names for this Abseil");

extern "C" {
void __tsan_acquire(void* addr);
void __tsan_release(void* addr);
}

namespace {

void* Real(const char* mangled) {
  void* f = dlsym(RTLD_NEXT, mangled);
  if (f == nullptr) {
    std::fprintf(stderr, "absl_tsan_shim: %s not found in Abseil: %s\n", mangled, dlerror());
    std::abort();
  }
  return f;
}

// The real function `mangled` as a plain function taking `this` first (the
// Itanium C++ ABI's calling convention for a non-virtual member function).
#define DPNAV_REAL(Type, mangled)                                 \
  static const auto real = reinterpret_cast<Type>(Real(mangled)); \
  (void)0

void Acquire(const void* addr) { __tsan_acquire(const_cast<void*>(addr)); }
void Release(const void* addr) { __tsan_release(const_cast<void*>(addr)); }

}  // namespace

namespace absl {

// --- Mutex: release before unlocking, acquire after locking. -------------

void Mutex::Lock() {
  DPNAV_REAL(void (*)(Mutex*), "_ZN4absl7debian35Mutex4LockEv");
  real(this);
  Acquire(this);
}

void Mutex::ReaderLock() {
  DPNAV_REAL(void (*)(Mutex*), "_ZN4absl7debian35Mutex10ReaderLockEv");
  real(this);
  Acquire(this);
}

bool Mutex::TryLock() {
  DPNAV_REAL(bool (*)(Mutex*), "_ZN4absl7debian35Mutex7TryLockEv");
  const bool locked = real(this);
  if (locked) Acquire(this);
  return locked;
}

bool Mutex::ReaderTryLock() {
  DPNAV_REAL(bool (*)(Mutex*), "_ZN4absl7debian35Mutex13ReaderTryLockEv");
  const bool locked = real(this);
  if (locked) Acquire(this);
  return locked;
}

void Mutex::Unlock() {
  DPNAV_REAL(void (*)(Mutex*), "_ZN4absl7debian35Mutex6UnlockEv");
  Release(this);
  real(this);
}

void Mutex::ReaderUnlock() {
  DPNAV_REAL(void (*)(Mutex*), "_ZN4absl7debian35Mutex12ReaderUnlockEv");
  Release(this);
  real(this);
}

// Conditions (Await, LockWhen*): absl evaluates a waiter's Condition inside
// the library, also in other threads while they unlock, at points this shim
// cannot annotate, so TSan would see those reads unordered. Here the waits
// are polls built from the annotated Lock/Unlock instead: the Condition is
// only evaluated by its waiter, holding the lock. Same contract (true on
// return, lock held; false on timeout, lock held), a little slower.

}  // namespace absl

namespace {

template <typename LockFn, typename UnlockFn>
bool PollUntil(const absl::Condition& cond, absl::Time deadline, LockFn lock, UnlockFn unlock) {
  while (!cond.Eval()) {
    if (absl::Now() >= deadline) return false;
    unlock();
    std::this_thread::sleep_for(std::chrono::microseconds(50));
    lock();
  }
  return true;
}

}  // namespace

namespace absl {

bool Mutex::AwaitWithDeadline(const Condition& cond, absl::Time deadline) {
  return PollUntil(
      cond, deadline, [this] { Lock(); }, [this] { Unlock(); });
}

void Mutex::Await(const Condition& cond) { AwaitWithDeadline(cond, absl::InfiniteFuture()); }

bool Mutex::AwaitWithTimeout(const Condition& cond, absl::Duration timeout) {
  return AwaitWithDeadline(cond, absl::Now() + timeout);
}

bool Mutex::LockWhenWithDeadline(const Condition& cond, absl::Time deadline) {
  Lock();
  return AwaitWithDeadline(cond, deadline);
}

void Mutex::LockWhen(const Condition& cond) { LockWhenWithDeadline(cond, absl::InfiniteFuture()); }

bool Mutex::LockWhenWithTimeout(const Condition& cond, absl::Duration timeout) {
  return LockWhenWithDeadline(cond, absl::Now() + timeout);
}

bool Mutex::ReaderLockWhenWithDeadline(const Condition& cond, absl::Time deadline) {
  ReaderLock();
  return PollUntil(
      cond, deadline, [this] { ReaderLock(); }, [this] { ReaderUnlock(); });
}

void Mutex::ReaderLockWhen(const Condition& cond) {
  ReaderLockWhenWithDeadline(cond, absl::InfiniteFuture());
}

bool Mutex::ReaderLockWhenWithTimeout(const Condition& cond, absl::Duration timeout) {
  return ReaderLockWhenWithDeadline(cond, absl::Now() + timeout);
}

// --- CondVar: the wait gives `mu` up and holds it again on return. --------

void CondVar::Wait(Mutex* mu) {
  DPNAV_REAL(void (*)(CondVar*, Mutex*), "_ZN4absl7debian37CondVar4WaitEPNS0_5MutexE");
  Release(mu);
  real(this, mu);
  Acquire(mu);
}

bool CondVar::WaitWithTimeout(Mutex* mu, absl::Duration timeout) {
  DPNAV_REAL(bool (*)(CondVar*, Mutex*, absl::Duration),
             "_ZN4absl7debian37CondVar15WaitWithTimeoutEPNS0_5MutexENS0_8DurationE");
  Release(mu);
  const bool r = real(this, mu, timeout);
  Acquire(mu);
  return r;
}

bool CondVar::WaitWithDeadline(Mutex* mu, absl::Time deadline) {
  DPNAV_REAL(bool (*)(CondVar*, Mutex*, absl::Time),
             "_ZN4absl7debian37CondVar16WaitWithDeadlineEPNS0_5MutexENS0_4TimeE");
  Release(mu);
  const bool r = real(this, mu, deadline);
  Acquire(mu);
  return r;
}

// --- Notification: Notify() happens before a wait that saw it. ------------
// (The waits' fast path reads an atomic inside the library, which TSan does
// not see; hence the edge on the Notification itself.)

void Notification::Notify() {
  DPNAV_REAL(void (*)(Notification*), "_ZN4absl7debian312Notification6NotifyEv");
  Release(this);
  real(this);
}

void Notification::WaitForNotification() const {
  DPNAV_REAL(void (*)(const Notification*),
             "_ZNK4absl7debian312Notification19WaitForNotificationEv");
  real(this);
  Acquire(this);
}

bool Notification::WaitForNotificationWithTimeout(absl::Duration timeout) const {
  DPNAV_REAL(bool (*)(const Notification*, absl::Duration),
             "_ZNK4absl7debian312Notification30WaitForNotificationWithTimeoutENS0_8DurationE");
  const bool notified = real(this, timeout);
  if (notified) Acquire(this);
  return notified;
}

bool Notification::WaitForNotificationWithDeadline(absl::Time deadline) const {
  DPNAV_REAL(bool (*)(const Notification*, absl::Time),
             "_ZNK4absl7debian312Notification31WaitForNotificationWithDeadlineENS0_4TimeE");
  const bool notified = real(this, deadline);
  if (notified) Acquire(this);
  return notified;
}

// --- BlockingCounter and Barrier: every arrival happens before the release.

bool BlockingCounter::DecrementCount() {
  DPNAV_REAL(bool (*)(BlockingCounter*), "_ZN4absl7debian315BlockingCounter14DecrementCountEv");
  Release(this);
  return real(this);
}

void BlockingCounter::Wait() {
  DPNAV_REAL(void (*)(BlockingCounter*), "_ZN4absl7debian315BlockingCounter4WaitEv");
  real(this);
  Acquire(this);
}

bool Barrier::Block() {
  DPNAV_REAL(bool (*)(Barrier*), "_ZN4absl7debian37Barrier5BlockEv");
  Release(this);
  const bool last = real(this);
  Acquire(this);
  return last;
}

// --- SpinLockWait: absl::call_once's slow path. -----------------------------
// A thread that finds the once-function running waits here (uninstrumented),
// then returns once the runner stored kOnceDone with release order into `w`
// (in instrumented header code); acquire on `w` so that the waiter sees what
// the once-function wrote.

namespace base_internal {

uint32_t SpinLockWait(std::atomic<uint32_t>* w, int n, const SpinLockWaitTransition trans[],
                      SchedulingMode scheduling_mode) {
  DPNAV_REAL(
      uint32_t(*)(std::atomic<uint32_t>*, int, const SpinLockWaitTransition*, SchedulingMode),
      "_ZN4absl7debian313base_internal12SpinLockWaitEPSt6atomicIjEiPKNS1_"
      "22SpinLockWaitTransitionENS1_14SchedulingModeE");
  const uint32_t r = real(w, n, trans, scheduling_mode);
  Acquire(w);
  return r;
}

}  // namespace base_internal

}  // namespace absl
