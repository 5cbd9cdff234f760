// io::parse_rig_map (rig map files for --rig).

#include <cstddef>
#include <cstdint>

#include "fuzz_common.h"
#include "io/rig_map.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace phasefusion;
    return fuzz::run_one([&] {
        io::RigMap m = io::parse_rig_map(fuzz::as_text(data, size), "fuzz.map");
        for (const io::RigSource& s : m.joints) {
            if (s.a.empty()) fuzz::fail("a target joint without a source");
            if (!s.b.empty() && !(s.t >= 0 && s.t <= 1)) fuzz::fail("lerp T outside [0, 1]");
        }
        if (!(m.metres_per_unit > 0)) fuzz::fail("metres_per_unit not > 0");
    });
}
