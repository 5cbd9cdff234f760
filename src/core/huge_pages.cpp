#include "core/huge_pages.h"

#include <sys/mman.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <new>
#include <string>

namespace phasefusion {

#ifdef __EMSCRIPTEN__
// WebAssembly has one linear memory and no pages to advise: plain heap memory, 64-byte aligned as
// the weights need, without the 2 MiB of padding an emulated mmap would keep. Not zeroed: both
// callers (a file read whole, weight memory) overwrite every byte, and a one-off 16 MB memset runs
// in the engine's baseline tier (~0.1 s). A model file is read() into it (huge_pages_enabled), as
// emscripten's file mmap is a copy anyway.
std::shared_ptr<void> map_huge_pages(size_t n_bytes) {
    if (n_bytes == 0) return nullptr;
    void* p = std::aligned_alloc(64, (n_bytes + 63) / 64 * 64);
    if (!p) throw std::bad_alloc();
    return std::shared_ptr<void>(p, [](void* q) { std::free(q); });
}

bool huge_pages_enabled() {
    return true;
}
#else
std::shared_ptr<void> map_huge_pages(size_t n_bytes) {
    const size_t n = (n_bytes + kHugePageBytes - 1) / kHugePageBytes * kHugePageBytes;
    if (n == 0) return nullptr;
    // One huge page more than needed, then the ends trimmed: only aligned 2 MiB ranges can become
    // huge pages, and mmap promises 4 KiB alignment.
    void* raw =
        ::mmap(nullptr, n + kHugePageBytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (raw == MAP_FAILED) throw std::bad_alloc();
    const auto start   = reinterpret_cast<uintptr_t>(raw);
    const auto aligned = (start + kHugePageBytes - 1) / kHugePageBytes * kHugePageBytes;
    if (aligned > start) ::munmap(raw, aligned - start);
    if (const uintptr_t end = aligned + n, raw_end = start + n + kHugePageBytes; raw_end > end)
        ::munmap(reinterpret_cast<void*>(end), raw_end - end);
    void* p = reinterpret_cast<void*>(aligned);
#ifdef MADV_HUGEPAGE
    ::madvise(p, n, MADV_HUGEPAGE);  // advice: refused or ignored, the pages are ordinary ones
#endif
    return std::shared_ptr<void>(p, [n](void* q) { ::munmap(q, n); });
}

bool huge_pages_enabled() {
    static const bool enabled = [] {
        std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
        std::string line;
        std::getline(in, line);
        return line.find("[always]") != std::string::npos || line.find("[madvise]") != std::string::npos;
    }();
    return enabled;
}
#endif

}  // namespace phasefusion
