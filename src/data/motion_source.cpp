#include "data/motion_source.h"

#include <cmath>

#include "core/error.h"
#include "io/bvh_reader.h"
#include "io/npy.h"
#include "io/rig_map.h"
#include "motion/hml_features.h"
#include "motion/hml_recover.h"
#include "motion/resample.h"

namespace phasefusion::data {
namespace fs = std::filesystem;

namespace {

motion::FeatureFrames features_of(const motion::JointPositions& joints, const motion::HmlSkeleton& sk,
                                  const fs::path& path) {
    PF_EXPECT_INPUT(joints.n_frames >= 2, (Where{path.string(), 0, "frames"}),
                    "{} frame(s): features need at least 2 (velocities)", joints.n_frames);
    auto f = motion::extract_hml_features(joints, sk).features;
    for (float v : f.values)
        PF_EXPECT_INPUT(std::isfinite(v), (Where{path.string(), 0, ""}),
                        "features are not finite (a zero-length bone in the mapped skeleton?)");
    return f;
}

}  // namespace

SourceMotion read_motion_features(const fs::path& path, const motion::HmlSkeleton& sk, const std::string& rig,
                                  double fps) {
    PF_EXPECT_INPUT(fs::exists(path), (Where{path.string(), 0, "--start-pose"}), "no such file");
    const std::string ext = path.extension().string();
    if (ext == ".bvh") {
        io::BVHFile bvh             = io::read_bvh(path);
        io::RigMap map              = io::select_rig_map(rig, bvh);
        motion::JointPositions smpl = io::bvh_to_smpl(bvh, map);
        SourceMotion m;
        m.joints   = motion::resample_linear(smpl, bvh.fps(), fps);
        m.features = features_of(m.joints, sk, path);
        return m;
    }
    PF_EXPECT_INPUT(ext == ".npy", (Where{path.string(), 0, "--start-pose"}),
                    "unknown extension '{}'; use .bvh or .npy (features [T, {}] or joints [T, {}, 3])", ext,
                    sk.feature_dim(), sk.n_joints());
    io::NpyArray a = io::read_npy(path);
    const auto D = static_cast<size_t>(sk.feature_dim()), J = static_cast<size_t>(sk.n_joints());
    for (double v : a.values)
        PF_EXPECT_INPUT(std::isfinite(v), (Where{path.string(), 0, "values"}), "non-finite value");
    if ((a.shape.size() == 1 && a.shape[0] == D) ||
        (a.shape.size() == 2 && a.shape[1] == D && a.shape[0] >= 1)) {
        SourceMotion m;
        m.features = motion::FeatureFrames(static_cast<int>(a.values.size() / D), static_cast<int>(D));
        for (size_t i = 0; i < a.values.size(); ++i) m.features.values[i] = static_cast<float>(a.values[i]);
        m.joints = motion::recover_from_ric(m.features, sk.n_joints());
        return m;
    }
    PF_EXPECT_INPUT(a.shape.size() == 3 && a.shape[1] == J && a.shape[2] == 3,
                    (Where{path.string(), 0, "shape"}),
                    "expected features [T, {}] or [{}], or joints [T, {}, 3]; got {}", D, D, J,
                    io::shape_to_string(a.shape));
    motion::JointPositions j(static_cast<int>(a.shape[0]), static_cast<int>(J));
    j.xyz.assign(a.values.begin(), a.values.end());
    SourceMotion m;
    m.features = features_of(j, sk, path);
    m.joints   = std::move(j);
    return m;
}

std::vector<float> pick_frame(const motion::FeatureFrames& f, int frame, const std::string& source) {
    PF_EXPECT_INPUT(frame >= -1 && frame < f.n_frames, (Where{source, 0, "--start-frame"}),
                    "must be in [0, {}] (the motion has {} feature frames) or -1 for the last, got {}",
                    f.n_frames - 1, f.n_frames, frame);
    const int t = frame < 0 ? f.n_frames - 1 : frame;
    return std::vector<float>(f.row(t), f.row(t) + f.dim);
}

}  // namespace phasefusion::data
