#pragma once

#include <functional>

namespace phasefusion::infer {

// The runtime's own threads for the products of the denoiser and the text encoder that are large
// enough to split (the paper model's layers: 1-3 MB of weights for a dozen rows). OpenBLAS's pool
// serves the decoder; this one is separate because a denoiser step is ~30 products of 0.1-0.3 ms:
// a helper that sleeps between them pays a wake-up each (tens of microseconds on a virtual
// machine), so a helper spins for a short while after its last part (kSpin) before it sleeps.
// Process-wide and thread-safe: a second caller while a run is in progress runs its parts alone.
class ComputeThreads {
  public:
    // Threads a run may use, the caller's included (1: the caller alone, no helper is started).
    static void set_count(int n);
    static int count();

    // part(i, n) for i in [0, n), n = count(): part 0 on the caller, the others on helpers; returns
    // when all are done. With one thread (or while another run is in progress) the caller runs
    // every part itself, in order.
    static void run(const std::function<void(int, int)>& part);
};

}  // namespace phasefusion::infer
