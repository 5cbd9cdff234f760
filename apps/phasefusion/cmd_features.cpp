#include "command.h"
#include "core/error.h"
#include "core/log.h"
#include "io/motion_npy.h"
#include "io/npy.h"
#include "motion/hml_features.h"
#include "motion/hml_skeleton.h"

namespace phasefusion::cli {

RunFn setup_features(CLI::App& app) {
    struct Options {
        std::string in, out, skeleton = "t2m", target;
    };
    auto o = std::make_shared<Options>();
    app.add_option("--in", o->in,
                   "Joint positions, float32/float64 npy [T, J, 3] (t2m: metres, kit: mm; Y up)")
        ->required();
    app.add_option("--out", o->out, "Where to write the features, float32 npy [T-1, D]")->required();
    app.add_option("--skeleton", o->skeleton, "Skeleton: t2m (22 joints, 263-d) or kit (21 joints, 251-d)")
        ->capture_default_str();
    app.add_option("--target-offsets", o->target,
                   "Target skeleton offsets npy [J, 3] (default: the built-in HumanML3D/KIT target)");
    return [o]() {
        const auto& sk = motion::skeleton_by_name(o->skeleton);
        auto joints    = io::read_joints_npy(o->in, sk.n_joints());
        std::vector<motion::Vec3> target;
        if (!o->target.empty()) target = io::read_offsets_npy(o->target, sk.n_joints());
        motion::HmlFeatureResult r;
        try {
            r = motion::extract_hml_features(joints, sk, target);
        } catch (Error& e) {
            e.set_file_if_empty(e.where().field == "target offsets" ? o->target : o->in);
            throw;
        }
        io::write_features_npy(o->out, r.features);
        log::info("features", "{}: {} frames -> {} x {} features", o->out, joints.n_frames,
                  r.features.n_frames, r.features.dim);
        return 0;
    };
}

}  // namespace phasefusion::cli
