// The C API's cost over the pipeline it wraps: text to joints for 196 frames through
// libphasefusion.so (pf_generate: the request checked, the result's arrays copied to float32)
// against model::TextToMotion::generate linked into this program as the CLI links it (the CLI's
// in-process figure), the same request, interleaved so that both see the same machine. One JSON
// object. Run on an idle machine.
#include <cstdio>

#include "bench_args.h"
#include "model/model_file.h"
#include "model/text_to_motion.h"
#include "phasefusion.h"
#include "timing.h"

int main(int argc, char** argv) {
    using namespace phasefusion;
    const bench::BenchArgs args =
        bench::parse_bench_args(argc, argv,
                                "bench_capi [--threads N] [--quick]: pf_generate against TextToMotion::generate, "
                                "196 frames of the bundled model\n",
                                true);
    const int reps = args.quick ? 10 : 60;

    pf_model* model = nullptr;
    if (pf_model_load(nullptr, &model) != PF_OK) {
        std::fprintf(stderr, "bench_capi: %s\n", pf_last_error());
        return 2;
    }
    pf_prompt prompt = pf_default_prompt();
    prompt.text      = "a person walks forward";
    prompt.frames    = 196;
    pf_options opts  = pf_default_options();
    opts.seed        = 1;
    opts.threads     = args.threads;

    const model::TextToMotion direct = model::TextToMotion::load(model::default_model_path());
    model::GenerateRequest q         = model::GenerateRequest::single(prompt.text, 196, 1);
    q.threads                        = args.threads;

    auto through_library = [&] {
        pf_result* r = nullptr;
        if (pf_generate(model, &prompt, 1, &opts, &r) != PF_OK) std::fprintf(stderr, "%s\n", pf_last_error());
        pf_result_free(r);
    };
    auto in_process = [&] { (void)direct.generate(q); };
    // Rounds of a few calls each, alternating, so that drift in the machine lands on both.
    std::vector<double> lib_ms, cli_ms;
    through_library();
    in_process();
    for (int round = 0; round < reps / 5; ++round) {
        const auto a = bench::time_it(through_library, 5, false);
        const auto b = bench::time_it(in_process, 5, false);
        lib_ms.push_back(a.median_ms);
        cli_ms.push_back(b.median_ms);
    }
    std::sort(lib_ms.begin(), lib_ms.end());
    std::sort(cli_ms.begin(), cli_ms.end());
    const double lib = lib_ms[lib_ms.size() / 2], cli = cli_ms[cli_ms.size() / 2];
    std::printf(
        "{\"bench\": \"capi\", \"frames\": 196, \"threads\": %d, \"calls_each\": %d, "
        "\"library_median_ms\": %.3f, \"in_process_median_ms\": %.3f, \"library_over_in_process\": %.4f}\n",
        args.threads, static_cast<int>(lib_ms.size()) * 5, lib, cli, lib / cli);
    pf_model_free(model);
    return 0;
}
