// io::BundleReader::parse, then every accessor on every entry of a bundle that validates.

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.h"
#include "io/bundle_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace phasefusion;
    return fuzz::run_one([&] {
        io::BundleReader r =
            io::BundleReader::parse(std::string(reinterpret_cast<const char*>(data), size), "fuzz.bundle");
        (void)r.json();
        (void)r.metadata("format");
        for (const std::string& name : r.names()) {
            if (!r.has(name)) fuzz::fail("names() lists an entry has() denies");
            io::BundleReader::TensorView t = r.tensor(name);
            uint64_t n                     = io::dtype_size(t.dtype);
            for (int64_t d : t.shape) n *= static_cast<uint64_t>(d);
            if (n != t.data.size()) fuzz::fail("tensor bytes != shape * dtype size");
            if (t.dtype == io::BundleDType::F32) {
                std::vector<int64_t> any(t.shape.size(), -1);
                std::vector<float> v = r.f32(name, any);
                if (v.size() * sizeof(float) != t.data.size()) fuzz::fail("f32() size");
            }
            if (t.dtype == io::BundleDType::U8 && t.shape.size() == 1) {
                if (r.bytes(name).size() != t.data.size()) fuzz::fail("bytes() size");
            }
        }
    });
}
