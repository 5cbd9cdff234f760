#include "infer/compute_threads.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace phasefusion::infer {

namespace {

inline void cpu_relax() {
#if defined(__x86_64__)
    _mm_pause();
#endif
}

// How long a helper keeps spinning after its last part: longer than the gap between two products
// of a denoiser step (attention, norms: microseconds), far shorter than the gap between requests.
constexpr auto kSpin = std::chrono::microseconds(300);

class Pool {
  public:
    void set_count(int n) { count_.store(std::clamp(n, 1, 64), std::memory_order_relaxed); }
    int count() const { return count_.load(std::memory_order_relaxed); }

    void run(const std::function<void(int, int)>& part) {
        const int n = count();
        std::unique_lock lock(run_mutex_, std::try_to_lock);
        if (n == 1 || !lock.owns_lock()) {
            for (int i = 0; i < n; ++i) part(i, n);
            return;
        }
        // Helpers start on the first run that needs them: a model with no large product starts none.
        for (; n_helpers_ < n - 1; ++n_helpers_) {
            // It waits for the generation after this one: read here, not when the thread starts,
            // which may be after this run is announced.
            const int index      = n_helpers_ + 1;
            const unsigned start = generation_.load(std::memory_order_relaxed);
            std::thread([this, index, start] { helper(index, start); }).detach();
        }
        job_ = &part;
        n_parts_.store(n, std::memory_order_relaxed);
        pending_.store(n - 1, std::memory_order_relaxed);
        generation_.fetch_add(1, std::memory_order_release);
        generation_.notify_all();
        part(0, n);
        while (pending_.load(std::memory_order_acquire) != 0) cpu_relax();
        job_ = nullptr;
    }

  private:
    void helper(int index, unsigned seen) {
        for (;;) {
            // Spin a while for the next run, then sleep until one is announced.
            const auto until = std::chrono::steady_clock::now() + kSpin;
            unsigned g       = generation_.load(std::memory_order_acquire);
            for (int i = 0; g == seen; ++i) {
                cpu_relax();
                if ((i & 255) == 255 && std::chrono::steady_clock::now() > until) {
                    generation_.wait(seen, std::memory_order_acquire);
                }
                g = generation_.load(std::memory_order_acquire);
            }
            seen        = g;
            const int n = n_parts_.load(std::memory_order_relaxed);
            if (index < n) {
                (*job_)(index, n);
                pending_.fetch_sub(1, std::memory_order_acq_rel);
            }
        }
    }

    std::mutex run_mutex_;  // one run at a time
    int n_helpers_ = 0;
    std::atomic<int> count_{1};
    std::atomic<unsigned> generation_{0};
    std::atomic<int> n_parts_{0}, pending_{0};
    const std::function<void(int, int)>* job_ = nullptr;
};

// Never destroyed: helpers run until the process ends (a static destructor would race them).
Pool& pool() {
    static Pool* p = new Pool;
    return *p;
}

}  // namespace

void ComputeThreads::set_count(int n) {
#if defined(__EMSCRIPTEN__) && !defined(__EMSCRIPTEN_PTHREADS__)
    n = 1;  // a WebAssembly module built without threads cannot start one
#endif
    pool().set_count(n);
}
int ComputeThreads::count() {
    return pool().count();
}
void ComputeThreads::run(const std::function<void(int, int)>& part) {
    pool().run(part);
}

}  // namespace phasefusion::infer
