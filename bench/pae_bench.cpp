// PAE throughput on this machine: training samples/s, encode and decode frames/s, for the paper
// configuration (128 phases, max frequency 30, sin+cos) and the CPU configuration of the defaults.
// Random inputs of the training shapes; prints one JSON object per case.
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>

#include "bench_args.h"
#include "core/runtime.h"
#include "phase/pae_model.h"
#include "timing.h"

namespace {

using phasefusion::phase::PAEBatch;
using phasefusion::phase::PAEConfig;

PAEBatch random_batch(const PAEConfig& c, int B, int T, int D) {
    PAEBatch b;
    b.features      = torch::randn({B, T, D});
    b.raw_features  = b.features.clone();
    b.mask          = torch::ones({B, T});
    b.encoder_input = torch::randn({B, D, c.encoder_frames});
    b.k             = torch::rand({B, T});
    b.periodic      = torch::ones({B, T}, torch::kBool);
    b.lengths.assign(B, T);
    b.ts.assign(B, 0);
    b.te.assign(B, T - 1);
    return b;
}

template <typename Fn>
double median_ms(Fn&& fn, int reps) {
    return phasefusion::bench::time_it(fn, reps).median_ms;
}

}  // namespace

int main(int argc, char** argv) {
    phasefusion::ensure_runtime_environment(argc, argv);
    const auto args = phasefusion::bench::parse_bench_args(
        argc, argv,
        "PAE throughput: training samples/s, encode and decode frames/s, paper and CPU configs, JSON lines\n"
        "Usage: bench_pae [--threads N]\n"
        "  --threads N  torch threads (default: all cores)\n",
        false);
    torch::set_num_threads(args.threads > 0 ? args.threads : phasefusion::runtime_threads());
    torch::manual_seed(0);
    const int D = 263, T = 96;
    struct Case {
        const char* name;
        PAEConfig config;
    };
    PAEConfig cpu;
    PAEConfig paper        = cpu;
    paper.decoder_channels = 512;
    paper.batch_size       = 128;
    for (const Case& k : {Case{"cpu_default", cpu}, Case{"paper", paper}}) {
        const PAEConfig& c = k.config;
        auto model         = std::make_shared<phasefusion::phase::PeriodicPAEImpl>(c, D);
        torch::optim::Adam opt(model->parameters(), torch::optim::AdamOptions(1e-4));
        auto batch      = random_batch(c, c.batch_size, T, D);
        double train_ms = median_ms(
            [&] {
                opt.zero_grad();
                auto loss = (model->reconstruct(batch) - batch.features).pow(2).mean();
                loss.backward();
                opt.step();
            },
            5);
        torch::NoGradGuard no_grad;
        auto eb          = random_batch(c, 32, T, D);
        auto params      = model->encode(eb.encoder_input);
        auto sig         = model->signal(params, eb.k, eb.periodic);
        double encode_ms = median_ms([&] { model->encode(eb.encoder_input); }, 10);
        double decode_ms = median_ms([&] { model->decode(model->signal(params, eb.k, eb.periodic)); }, 10);
        int64_t n_params = 0;
        for (const auto& p : model->parameters()) n_params += p.numel();
        nlohmann::json j = {{"name", std::string("pae_") + k.name},
                            {"threads", torch::get_num_threads()},
                            {"n_phases", c.n_phases},
                            {"decoder_channels", c.decoder_channels},
                            {"parameters", n_params},
                            {"window_frames", T},
                            {"train_batch", c.batch_size},
                            {"train_step_ms", train_ms},
                            {"train_samples_per_s", c.batch_size * 1000.0 / train_ms},
                            {"encode_windows_per_s", 32 * 1000.0 / encode_ms},
                            {"encode_frames_per_s", 32.0 * T * 1000.0 / encode_ms},
                            {"decode_frames_per_s", 32.0 * T * 1000.0 / decode_ms}};
        std::cout << j.dump() << std::endl;
    }
    return 0;
}
