// The clean-up stage (rig/motion_cleanup.h) on the bundled model, raw against cleaned, one JSON
// object: per prompt and seed (10 s at 20 fps, default settings) the horizontal speed of a foot
// joint while the features say it touches, GMD's foot skating ratio, the spread of bone lengths
// over the clip, the median height of the lowest foot joint; the wrap of an in-place loop; and the
// clean-up's time per 200 frames. Torch-free.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench_args.h"
#include "eval/foot_metrics.h"
#include "eval/join_metrics.h"
#include "eval/motion_smoothness.h"
#include "model/model_file.h"
#include "model/text_to_motion.h"
#include "motion/hml_skeleton.h"
#include "motion/rigid_fit.h"
#include "rig/foot_contacts.h"
#include "timing.h"

using namespace phasefusion;
using nlohmann::json;

namespace {

// FlowMDM's jerk (the L1 norm over xyz of the third difference) of one joint, averaged over frames.
double mean_joint_jerk(const motion::JointPositions& p, int j) {
    double s = 0;
    for (int t = 3; t < p.n_frames; ++t) {
        const motion::Vec3 e = p.at(t, j) - p.at(t - 1, j) * 3 + p.at(t - 2, j) * 3 - p.at(t - 3, j);
        s += std::abs(e.x) + std::abs(e.y) + std::abs(e.z);
    }
    return p.n_frames > 3 ? s / (p.n_frames - 3) : 0;
}

json measure(const motion::JointPositions& p, const rig::FootContacts& said, const rig::FootContacts& locked,
             double fps) {
    return {{"contact_foot_speed_mps", eval::contact_foot_speed(p, said.on, fps)},
            {"contact_foot_speed_locked_contacts_mps", eval::contact_foot_speed(p, locked.on, fps)},
            {"skating_ratio", eval::foot_skating_ratio(p, {10, 11}, 0.05, 0.5 / fps, 5)},
            {"skating_ratio_whole", eval::foot_skating_ratio(p, {10, 11}, 0.05, 0.5 / fps, 1)},
            {"bone_length_spread_mm", 1000 * eval::bone_length_spread(p, motion::t2m_skeleton().parents)},
            {"lowest_foot_median_m", eval::median_lowest_foot(p)},
            {"below_floor_mm", 1000 * eval::below_floor(p)},
            {"mean_max_joint_jerk", eval::mean_of(eval::max_joint_jerk(p))},
            {"mean_jerk_knees_wrists",
             {mean_joint_jerk(p, 4), mean_joint_jerk(p, 5), mean_joint_jerk(p, 20), mean_joint_jerk(p, 21)}}};
}

// The loop's wrap: mean joint step from the last frame to the next cycle's first, over the median
// step of the loop itself.
double wrap_ratio(const motion::JointPositions& p, const motion::JointPositions& next) {
    const motion::JointPositions with = motion::concat_frames(p, next);
    return eval::join_step(with, p.n_frames) / eval::median_frame_step(p);
}

// The same wrap step over the mean step at the loop's other cycle boundaries (the same phase of the
// motion): 1 when the seam is no different from a join between cycles inside the loop.
double wrap_over_same_phase(const motion::JointPositions& p, const motion::JointPositions& next, int cycles) {
    const motion::JointPositions with = motion::concat_frames(p, next);
    if (cycles < 2) return 0;
    double inside = 0;
    for (int k = 1; k < cycles; ++k)
        inside += eval::join_step(with, static_cast<int>(std::lround(k * p.n_frames / double(cycles))));
    return eval::join_step(with, p.n_frames) / (inside / (cycles - 1));
}

}  // namespace

int main(int argc, char** argv) {
    const auto args = bench::parse_bench_args(
        argc, argv,
        "bench_cleanup [--threads N] [--quick]: raw vs cleaned motion of the bundled model, one JSON object\n"
        "  --quick  one seed per prompt and fewer timing repetitions\n",
        true);
    const auto gen                         = model::TextToMotion::load(model::default_model_path());
    const std::vector<std::string> prompts = {"a person walks forward", "a tired person trudges forward",
                                              "a man strolls ahead slowly", "a person runs"};
    const std::vector<uint64_t> seeds =
        args.quick ? std::vector<uint64_t>{1} : std::vector<uint64_t>{1, 2, 3};
    json out;
    out["machine"] = "see docs/cleanup.md";
    json cases     = json::array();
    auto run       = [&](const std::string& text, uint64_t seed, bool loop, bool in_place) {
        model::GenerateRequest q = model::GenerateRequest::single(text, 200, seed);
        q.loop = loop, q.in_place = in_place, q.threads = args.threads;
        return gen.generate(q);
    };
    for (const auto& text : prompts)
        for (uint64_t seed : seeds) {
            const model::GeneratedMotion m = run(text, seed, false, false);
            const rig::FootContacts said   = rig::contacts_from_features(m.features);
            const rig::FootContacts locked{m.joints.n_frames, m.contacts};
            cases.push_back(
                {{"text", text},
                 {"seed", seed},
                 {"raw", measure(m.raw_joints, said, locked, m.fps)},
                 {"rigid_only",
                  measure(motion::rigid_joints(m.raw_joints, motion::t2m_skeleton()), said, locked, m.fps)},
                 {"cleaned", measure(m.joints, said, locked, m.fps)}});
        }
    out["cases"] = cases;
    {
        const model::GeneratedMotion m           = run("someone sprints forward", 7, false, false);
        out["sprint_seed7_lowest_foot_median_m"] = {{"raw", eval::median_lowest_foot(m.raw_joints)},
                                                    {"cleaned", eval::median_lowest_foot(m.joints)}};
    }
    {
        json loops = json::array();
        for (uint64_t seed : seeds) {
            model::GenerateRequest q = model::GenerateRequest::single("a person runs", 200, seed);
            q.loop = q.in_place              = true;
            q.threads                        = args.threads;
            q.cleanup                        = false;
            const model::GeneratedMotion raw = gen.generate(q);
            q.cleanup                        = true;
            const model::GeneratedMotion m   = gen.generate(q);
            loops.push_back({{"seed", seed},
                             {"frames", m.joints.n_frames},
                             {"cycles", m.loop_cycles},
                             {"wrap_over_median_step",
                              {{"raw", wrap_ratio(raw.joints, raw.loop_next)},
                               {"cleaned", wrap_ratio(m.joints, m.loop_next)}}},
                             {"wrap_over_same_phase_step",
                              {{"raw", wrap_over_same_phase(raw.joints, raw.loop_next, raw.loop_cycles)},
                               {"cleaned", wrap_over_same_phase(m.joints, m.loop_next, m.loop_cycles)}}}});
        }
        out["loop_wrap_in_place_run"] = loops;
    }
    {
        // The stage alone on a 200-frame walk: what generate adds.
        model::GenerateRequest q         = model::GenerateRequest::single("a person walks forward", 200, 1);
        q.cleanup                        = false;
        q.threads                        = args.threads;
        const model::GeneratedMotion raw = gen.generate(q);
        const auto t                     = bench::time_it(
            [&] {
                model::GeneratedMotion m = raw;
                model::clean_generated_motion(m, q);
            },
            args.quick ? 20 : 200);
        out["cleanup_ms_per_200_frames"] = {
            {"median", t.median_ms}, {"p90", t.p90_ms}, {"min", t.min_ms}, {"n", t.n}};
    }
    std::printf("%s\n", out.dump(1).c_str());
    return 0;
}
