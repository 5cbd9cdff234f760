#pragma once

// Anonymous memory for large, long-read buffers (model files, weights) that the kernel may back
// with transparent huge pages. Each first touch of a 4 KiB page is a page fault; on a virtual
// machine with shadow paging it is a trap to the host (measured here: ~7 us each, and a file mapped
// with MAP_POPULATE still pays one per page on its first read), so 16 MB touched page by page
// costs tens of ms, and in 2 MiB pages a fraction of one.

#include <cstddef>
#include <memory>

namespace phasefusion {

constexpr size_t kHugePageBytes = size_t{2} << 20;

// n_bytes rounded up to whole huge pages, starting on a huge-page boundary, read-write, zero (fresh
// pages, touched only when used), advised as huge pages; unmapped with its last owner. Where the
// kernel gives no huge pages these are ordinary pages. Throws std::bad_alloc when mmap fails. (The
// browser build: 64-byte aligned heap memory, not zeroed; huge_pages.cpp says why.)
std::shared_ptr<void> map_huge_pages(size_t n_bytes);

// Whether madvised memory gets transparent huge pages here (Linux: "always" or "madvise" in
// /sys/kernel/mm/transparent_hugepage/enabled), read once.
bool huge_pages_enabled();

}  // namespace phasefusion
