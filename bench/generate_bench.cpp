// Text-to-motion latency with a model file: text -> joints and text -> BVH text, batch 1, at 196
// frames (9.8 s, HumanML3D's default) and 1960 frames (10x), in one run; prints one JSON object a
// case and the 10x/1x ratios. The model: $PHASEFUSION_MODEL or the bundled default model.
#include <cstdio>
#include <string>

#include "bench_args.h"
#include "io/bvh_writer.h"
#include "io/joints_to_bvh.h"
#include "model/model_file.h"
#include "model/text_to_motion.h"
#include "motion/hml_skeleton.h"
#include "timing.h"

using namespace phasefusion;

int main(int argc, char** argv) {
    const auto args = bench::parse_bench_args(
        argc, argv,
        "bench_generate [--threads N] [--quick]: generate latency, 196 and 1960 frames, joints and BVH\n"
        "  --threads N  threads (default 2)\n  --quick      fewer repetitions\n",
        true);
    const int threads    = args.threads > 0 ? args.threads : 2;
    const auto path      = model::default_model_path();
    auto gen             = model::TextToMotion::load(path);
    const int reps       = args.quick ? 3 : 9;
    double ms[2][2]      = {};
    const int lengths[2] = {196, 1960};
    for (int li = 0; li < 2; ++li) {
        for (int bvh = 0; bvh < 2; ++bvh) {
            auto q       = model::GenerateRequest::single("a person walks forward", lengths[li]);
            q.threads    = threads;
            size_t bytes = 0;
            auto t       = bench::time_it(
                [&] {
                    auto m = gen.generate(q);
                    if (bvh) {
                        io::JointsToBVHOptions o;
                        bytes = io::format_bvh(io::joints_to_bvh(m.joints, motion::t2m_skeleton(), o)).size();
                    } else {
                        bytes = m.joints.xyz.size() * sizeof(double);
                    }
                },
                reps);
            ms[li][bvh] = t.median_ms;
            std::printf(
                "{\"case\": \"text_to_%s\", \"frames\": %d, \"batch\": 1, \"threads\": %d, \"steps\": %d, "
                "\"median_ms\": %.2f, \"p90_ms\": %.2f, \"min_ms\": %.2f, \"n\": %d, \"output_bytes\": %zu, "
                "\"model\": \"%s\"}\n",
                bvh ? "bvh" : "joints", lengths[li], threads, q.steps, t.median_ms, t.p90_ms, t.min_ms, t.n,
                bytes, gen.info().name.c_str());
        }
    }
    std::printf("{\"case\": \"ratio_10x_over_1x\", \"joints\": %.3f, \"bvh\": %.3f}\n", ms[1][0] / ms[0][0],
                ms[1][1] / ms[0][1]);
    return 0;
}
