#include "infer/weights.h"

#include <mutex>

#include "core/huge_pages.h"
#include "io/bundle_file.h"

namespace phasefusion::infer {
namespace {

constexpr size_t kBlock     = size_t{8} << 20;  // a small model's weights fit in a few
constexpr size_t kAlignment = 64;

size_t round_up(size_t n, size_t to) {
    return (n + to - 1) / to * to;
}

// The block being filled: allocations follow each other (a model's tensors in load order). Nothing
// is reused inside a block; a block goes when its last array does, so a process that loads and drops
// models keeps at most this one block beyond the models alive.
struct Heap {
    std::mutex mutex;
    std::shared_ptr<void> block;
    size_t used = 0, size = 0;
};

Heap& heap() {
    static Heap h;
    return h;
}

}  // namespace

std::shared_ptr<void> allocate_weight_bytes(size_t n_bytes) {
    n_bytes = round_up(n_bytes == 0 ? 1 : n_bytes, kAlignment);
    // Large arrays get a block of their own rather than ending the current one early.
    if (n_bytes > kBlock / 2) return map_huge_pages(n_bytes);
    Heap& h = heap();
    const std::lock_guard lock(h.mutex);
    if (!h.block || h.size - h.used < n_bytes) {
        h.block = map_huge_pages(kBlock);
        h.used  = 0;
        h.size  = kBlock;
    }
    void* p = static_cast<char*>(h.block.get()) + h.used;
    h.used += n_bytes;
    return std::shared_ptr<void>(h.block, p);
}

Weights read_weights(const io::BundleReader& r, std::string_view name, const std::vector<int64_t>& shape) {
    const size_t n = r.f32_size(name, shape);  // a wrong dtype or shape throws before memory is taken
    return Weights::make(n, [&](float* out) { r.f32_into(name, shape, std::span(out, n)); });
}

}  // namespace phasefusion::infer
