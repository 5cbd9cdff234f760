// parse_npy on arbitrary bytes.

#include <cstddef>
#include <cstdint>

#include "fuzz_common.h"
#include "io/npy.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace phasefusion;
    return fuzz::run_one([&] {
        io::NpyArray a = io::parse_npy(fuzz::as_text(data, size), "fuzz.npy");
        if (a.values.size() != a.size()) fuzz::fail("values.size() != product(shape)");
    });
}
