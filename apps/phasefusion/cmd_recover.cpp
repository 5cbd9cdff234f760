#include "command.h"
#include "core/log.h"
#include "io/motion_npy.h"
#include "io/npy.h"
#include "motion/hml_recover.h"
#include "motion/hml_skeleton.h"

namespace phasefusion::cli {

RunFn setup_recover(CLI::App& app) {
    struct Options {
        std::string in, out, skeleton = "t2m";
    };
    auto o = std::make_shared<Options>();
    app.add_option("--in", o->in, "HumanML3D features npy [T, 263] (t2m) or [T, 251] (kit)")->required();
    app.add_option("--out", o->out, "Where to write joint positions, float32 npy [T, J, 3]")->required();
    app.add_option("--skeleton", o->skeleton, "Skeleton: t2m or kit")->capture_default_str();
    return [o]() {
        const auto& sk = motion::skeleton_by_name(o->skeleton);
        auto feats     = io::read_features_npy(o->in, sk.feature_dim());
        auto joints    = motion::recover_from_ric(feats, sk.n_joints());
        io::write_joints_npy(o->out, joints);
        log::info("recover", "{}: {} frames, {} joints", o->out, joints.n_frames, joints.n_joints);
        return 0;
    };
}

}  // namespace phasefusion::cli
