// Sampling latency of the phase-parameter diffusion model (text encoding + all denoising steps,
// not the PAE decode) for the paper configuration (8 layers, 512-d, ff 1024) and the CPU one
// (4 layers, 256-d, ff 512), 128 phases, seeded random weights: batch 1 and 32, 50 DDIM and 1000
// DDPM steps, guidance with the two passes batched into one forward or run separately.
// Prints one JSON object per case (median and p90 over the repetitions).
// Usage: bench_diffusion [--threads N] [--quick] (quick: DDPM at batch 1 only, fewer repetitions)
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "bench_args.h"
#include "core/runtime.h"
#include "diffusion/diffusion_model.h"
#include "text/word_vocabulary.h"
#include "timing.h"

namespace {

using namespace phasefusion::diffusion;
using phasefusion::bench::time_it;
using phasefusion::bench::Timing;

}  // namespace

int main(int argc, char** argv) {
    phasefusion::ensure_runtime_environment(argc, argv);
    const auto args = phasefusion::bench::parse_bench_args(
        argc, argv,
        "Diffusion sampling latency (DDIM/DDPM, batched vs separate guidance), one JSON object per case\n"
        "Usage: bench_diffusion [--threads N] [--quick]\n"
        "  --threads N  torch threads (default 2)\n"
        "  --quick      DDPM at batch 1 only, fewer repetitions\n",
        true);
    const int threads = args.threads > 0 ? args.threads : 2;
    const bool quick  = args.quick;
    torch::set_num_threads(threads);
    torch::manual_seed(0);
    const int M = 128, D = 263;
    auto vocab = phasefusion::text::WordVocabulary::from_captions(
                     {"a person walks forward", "someone raises both hands", "a man jumps in place"})
                     .serialize();
    struct Config {
        const char* name;
        DiffusionConfig config;
    };
    for (const auto& [name, config] :
         {Config{"cpu", DiffusionConfig{}}, Config{"paper", DiffusionConfig::paper()}}) {
        DiffusionModel m = make_diffusion_model(config, M, D, vocab);
        m.net->eval();
        long long n_params = 0;
        for (const auto& p : m.net->parameters()) n_params += p.numel();
        for (int batch : {1, 32}) {
            std::vector<std::string> captions(batch, "a person walks forward");
            auto poses = torch::zeros({batch, D});
            for (auto kind : {SamplerKind::DDIM, SamplerKind::DDPM}) {
                if (quick && kind == SamplerKind::DDPM && batch > 1) continue;
                for (auto mode : {GuidanceMode::Batched, GuidanceMode::Separate}) {
                    SamplerOptions o;
                    o.kind          = kind;
                    o.steps         = 50;
                    o.seed          = 1;
                    o.guidance.mode = mode;
                    // A 1000-step DDPM run is its own warm-up; at batch 32 one run is enough.
                    const bool ddpm = kind == SamplerKind::DDPM;
                    const int reps  = ddpm ? (quick || batch > 1 ? 1 : 2) : (quick ? 3 : 7);
                    Timing t = time_it([&] { m.sample_phase_params(captions, poses, o); }, reps, !ddpm);
                    const int steps  = kind == SamplerKind::DDPM ? config.diffusion_steps : o.steps;
                    nlohmann::json j = {
                        {"name", std::string("diffusion_sample_") + name},
                        {"config", name},
                        {"parameters", n_params},
                        {"sampler", kind == SamplerKind::DDPM ? "ddpm" : "ddim"},
                        {"steps", steps},
                        {"batch", batch},
                        {"guidance", mode == GuidanceMode::Batched ? "batched" : "separate"},
                        {"threads", threads},
                        {"n", t.n},
                        {"median_ms", t.median_ms},
                        {"p90_ms", t.p90_ms},
                        // On a shared machine the minimum is the least disturbed figure.
                        {"min_ms", t.min_ms},
                        {"ms_per_step", t.median_ms / steps},
                        {"samples_per_s", 1000.0 * batch / t.median_ms},
                    };
                    std::cout << j.dump() << std::endl;
                }
            }
        }
    }
    return 0;
}
