#include <cstdio>

#include "command.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "eval/diffusion_eval.h"

namespace phasefusion::cli {

RunFn setup_eval_diffusion(CLI::App& app) {
    auto o    = std::make_shared<eval::DiffusionEvalOptions>();
    auto json = std::make_shared<std::string>();
    auto seed = std::make_shared<long long>(0);
    app.add_option("--model", o->model_dir, "Model folder with pae.pfb and diffusion.pfb")->required();
    app.add_option("--data", o->data_dir, "Dataset folder (HumanML3D layout) with texts/")->required();
    app.add_option("--split", o->split, "Split to evaluate on")->capture_default_str();
    app.add_option("--guidance", o->guidance, "Guidance scales to sweep")
        ->capture_default_str()
        ->delimiter(',');
    app.add_option("--steps", o->steps, "DDIM steps")->capture_default_str()->check(CLI::Range(1, 100000));
    app.add_flag("--ddpm", o->ddpm, "Sample with DDPM (all steps) instead of DDIM");
    app.add_option("--frames", o->n_frames, "Frames generated per caption")
        ->capture_default_str()
        ->check(CLI::Range(1, 10000));
    app.add_option("--window", o->window, "Frames compared per alignment")
        ->capture_default_str()
        ->check(CLI::Range(1, 10000));
    app.add_option("--max-labels", o->max_labels, "Evaluate at most this many labels (0: all)")
        ->check(CLI::Range(0, 1000000));
    app.add_option("--samples-per-label", o->samples_per_label, "Generations per label (consecutive seeds)")
        ->capture_default_str()
        ->check(CLI::Range(1, 1000));
    app.add_option("--seed", *seed, "Sampling seed")
        ->capture_default_str()
        ->check(CLI::Range(0LL, 1LL << 62));
    app.add_option("--threads", o->threads, "Threads (default: all cores)")->check(CLI::Range(1, 256));
    app.add_option("--samples-dir", o->samples_dir,
                   "Also write features and joints npy of the first --n-write labels here");
    app.add_option("--n-write", o->n_write, "Samples to write")
        ->capture_default_str()
        ->check(CLI::Range(0, 100000));
    app.add_option("--write-guidance", o->write_guidance, "Guidance of the written samples")
        ->capture_default_str();
    app.add_option("--json", *json, "Also write the report here (stdout always gets it)");
    return [o, json, seed]() {
        for (double s : o->guidance)
            if (!(s >= 0 && s <= 100))
                throw Error(ErrorKind::BadInput, Where{"", 0, "--guidance"}, "scales must be in [0, 100]");
        o->seed            = static_cast<uint64_t>(*seed);
        std::string report = eval::evaluate_diffusion(*o);
        if (!json->empty()) write_file_atomic(*json, report + "\n");
        std::printf("%s\n", report.c_str());
        return 0;
    };
}

}  // namespace phasefusion::cli
