// phase::PAEConfig::from_json and diffusion::DiffusionConfig::from_json, and a to_json -> from_json
// round trip of what they accept.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "diffusion/diffusion_config.h"
#include "fuzz_common.h"
#include "phase/pae_config.h"

namespace {

// With PF_FUZZ_SKIP_KNOWN=1 in the environment, inputs that hit a bug already on file
// (fuzz/regressions/config/) are skipped, so that a long run can look past them:
//  1. json::parse throws out_of_range for a number that overflows a double ("1e999"); from_json
//     catches only parse_error, so a nlohmann exception escapes instead of a BadInput Error.
//  2. an int field holding a float outside int's range ("n_phases": 1e10): nlohmann's get<int>()
//     converts it with static_cast, undefined behaviour (UBSan float-cast-overflow).
bool hits_known_bug(const std::string& text) {
    static const bool skip = [] {
        const char* v = std::getenv("PF_FUZZ_SKIP_KNOWN");
        return v != nullptr && std::string(v) == "1";
    }();
    if (!skip) return false;
    static const std::set<std::string> int_fields = {"n_phases",
                                                     "max_frequency",
                                                     "encoder_frames",
                                                     "encoder_channels",
                                                     "encoder_hidden",
                                                     "decoder_channels",
                                                     "decoder_kernel",
                                                     "deepphase_phases",
                                                     "deepphase_kernel",
                                                     "window_frames",
                                                     "window_stride",
                                                     "min_frames",
                                                     "batch_size",
                                                     "steps",
                                                     "validate_every",
                                                     "checkpoint_every",
                                                     "seed",
                                                     "threads",
                                                     "segments.min_length",
                                                     "segments.pool_size",
                                                     "segments.min_separation"};
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error&) {
        return false;
    } catch (const nlohmann::json::exception&) {
        return true;  // 1
    }
    if (!j.is_object()) return false;
    for (const auto& [key, value] : j.items()) {
        if (!value.is_number_float() || !int_fields.count(key)) continue;
        const double d = value.get<double>();
        if (!(d > -2147483649.0 && d < 2147483648.0)) return true;  // 2
    }
    return false;
}

}  // namespace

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
    if (hits_known_bug(text)) return 0;
    // The same bytes through both configs: they share core/config_json but differ in fields.
    fuzz::run_one([&] { round_trip<phase::PAEConfig>(text); });
    return fuzz::run_one([&] { round_trip<diffusion::DiffusionConfig>(text); });
}
