#pragma once

// Where the runtime's weights live: read-only arrays carved out of large blocks of memory that the
// kernel may back with transparent huge pages (core/huge_pages.h). Loading a model then touches a
// dozen 2 MiB pages instead of thousands of 4 KiB ones, each a page fault (with one std::vector per
// tensor, more than half of a 16 MB model's load on a virtual machine). Only where the floats live
// changes, not their values or the arithmetic on them.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

namespace phasefusion::io {
class BundleReader;
}

namespace phasefusion::infer {

// An immutable array in weight memory. Copies share it; the block it lies in is freed with the last
// array in it. Empty: data() is nullptr.
template <class T>
class ConstArray {
  public:
    ConstArray() = default;

    const T* data() const { return data_.get(); }
    size_t size() const { return size_; }
    bool empty() const { return size_ == 0; }
    const T* begin() const { return data(); }
    const T* end() const { return data() + size_; }
    const T& operator[](size_t i) const { return data_.get()[i]; }
    std::span<const T> span() const { return {data(), size_}; }

    // n values written once by fill(T* out) (all n of them: the memory comes uninitialised).
    template <class Fill>
    static ConstArray make(size_t n, Fill&& fill);

  private:
    std::shared_ptr<const T> data_;
    size_t size_ = 0;
};

using Weights = ConstArray<float>;

// n_bytes, 64-byte aligned and uninitialised, from the process's weight memory (thread-safe); the
// pointer shares ownership of its block. Throws std::bad_alloc when the system has no memory.
std::shared_ptr<void> allocate_weight_bytes(size_t n_bytes);

// BundleReader::f32 (the same checks and errors) into weight memory.
Weights read_weights(const io::BundleReader& r, std::string_view name, const std::vector<int64_t>& shape);

template <class T>
template <class Fill>
ConstArray<T> ConstArray<T>::make(size_t n, Fill&& fill) {
    ConstArray a;
    if (n == 0) return a;
    std::shared_ptr<void> bytes = allocate_weight_bytes(n * sizeof(T));
    T* p                        = static_cast<T*>(bytes.get());
    fill(p);
    a.data_ = std::shared_ptr<const T>(std::move(bytes), p);
    a.size_ = n;
    return a;
}

}  // namespace phasefusion::infer
