// A pthread_once for CGAL's lazy exact numbers without a system call per initialisation.
//
// CGAL's lazy kernel (Epeck, CGAL 5.5) guards the exact value of every lazy node with a
// std::once_flag, so an exact evaluation runs std::call_once, and so pthread_once, once per node
// of the construction DAG it evaluates. glibc's pthread_once ends every initialisation it runs
// with a futex wake system call, whether or not a thread waits: on real models that call and
// its kernel entry were a quarter of the mesher's time. The mesher is linked with
// `--wrap=pthread_once` (mesher/CMakeLists.txt), which sends the calls made from the objects of
// the executable (CGAL's inlined code among them) here; calls made inside shared libraries go
// to glibc as before. This version has the same states as glibc's (0: not run, 1: running,
// 2: done; no fork generations, since dmesh does not fork while initialising) and wakes only
// when some thread has waited.
#include <linux/futex.h>
#include <pthread.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <climits>

namespace {

constexpr int notRun = 0, running = 1, done = 2;

/// Threads waiting, in this wrapper, for an initialisation to finish (any flag): the thread that
/// finishes one wakes the flag's waiters only when this is not zero.
std::atomic<int> waiters{0};

std::atomic<int>& state(pthread_once_t* control) {
    static_assert(sizeof(pthread_once_t) == sizeof(std::atomic<int>));
    return *reinterpret_cast<std::atomic<int>*>(control);
}

void futex(std::atomic<int>& word, int op, int value) {
    syscall(SYS_futex, reinterpret_cast<int*>(&word), op, value, nullptr, nullptr, 0);
}

/// Marks the flag `to` (done, or not run again after a throw) and wakes its waiters, if any.
/// The store and the load of `waiters` are sequentially consistent: a waiter that registers
/// after the load sees the new state in its futex wait and does not sleep.
void finish(std::atomic<int>& s, int to) {
    s.store(to, std::memory_order_seq_cst);
    if (waiters.load(std::memory_order_seq_cst) != 0) futex(s, FUTEX_WAKE_PRIVATE, INT_MAX);
}

}  // namespace

extern "C" int __wrap_pthread_once(pthread_once_t* control, void (*init)()) {
    std::atomic<int>& s = state(control);
    if (s.load(std::memory_order_acquire) == done) return 0;
    while (true) {
        int expected = notRun;
        if (s.compare_exchange_strong(expected, running, std::memory_order_acquire)) {
            try {
                init();
            } catch (...) {
                // std::call_once: an initialisation that throws leaves the flag unset.
                finish(s, notRun);
                throw;
            }
            finish(s, done);
            return 0;
        }
        if (expected == done) return 0;
        waiters.fetch_add(1, std::memory_order_seq_cst);
        if (s.load(std::memory_order_seq_cst) == running) futex(s, FUTEX_WAIT_PRIVATE, running);
        waiters.fetch_sub(1, std::memory_order_seq_cst);
        if (s.load(std::memory_order_acquire) == done) return 0;
    }
}
