// phase::PAEConfig::from_json and diffusion::DiffusionConfig::from_json, and a to_json -> from_json
// round trip of what they accept.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "diffusion/diffusion_config.h"
#include "fuzz_common.h"
#include "phase/pae_config.h"

// What from_json accepts, to_json writes back so that from_json accepts it again, unchanged.
template <class Config>
void round_trip(const std::string& text) {
    using phasefusion::Error;
    Config c       = Config::from_json(text, "fuzz.json");
    std::string j1 = c.to_json();
    Config again;
    try {
        again = Config::from_json(j1, "fuzz.json (to_json)");
    } catch (const Error& e) {
        std::fprintf(stderr, "to_json output refused: %s\n%s\n", e.what(), j1.c_str());
        phasefusion::fuzz::fail("from_json(to_json(c)) throws");
    }
    if (again.to_json() != j1) phasefusion::fuzz::fail("to_json round trip differs");
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace phasefusion;
    const std::string text(reinterpret_cast<const char*>(data), size);
    // The same bytes through both configs: they share core/config_json but differ in fields.
    fuzz::run_one([&] { round_trip<phase::PAEConfig>(text); });
    return fuzz::run_one([&] { round_trip<diffusion::DiffusionConfig>(text); });
}
