#include "core/huge_pages.h"

#include <sys/mman.h>

#include <cstdint>
#include <fstream>
#include <new>
#include <string>

namespace phasefusion {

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

}  // namespace phasefusion
