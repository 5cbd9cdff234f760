#include <nlohmann/json.hpp>

#include "command.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/log.h"
#include "io/bvh_reader.h"
#include "io/motion_npy.h"
#include "io/npy.h"
#include "io/pose_strip.h"
#include "motion/hml_recover.h"
#include "motion/hml_skeleton.h"

namespace phasefusion::cli {
namespace fs = std::filesystem;

namespace {

// The .json output of generate: joints [T][J][3].
motion::JointPositions read_motion_json(const fs::path& path) {
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(read_file(path));
    } catch (const nlohmann::json::exception& e) {
        PF_FAIL_INPUT((Where{path.string(), 0, ""}), "not JSON: {}", e.what());
    }
    PF_EXPECT_INPUT(j.value("format", "") == "phasefusion-motion" && j.contains("joints") &&
                        j["joints"].is_array() && !j["joints"].empty(),
                    (Where{path.string(), 0, "joints"}), "not a phasefusion-motion file with joints");
    const int T = static_cast<int>(j["joints"].size()), J = static_cast<int>(j["joints"][0].size());
    motion::JointPositions out(T, J);
    for (int t = 0; t < T; ++t) {
        const auto& f = j["joints"][static_cast<size_t>(t)];
        PF_EXPECT_INPUT(f.is_array() && static_cast<int>(f.size()) == J, (Where{path.string(), 0, "joints"}),
                        "frame {} has {} joints, frame 0 has {}", t, f.size(), J);
        for (int k = 0; k < J; ++k)
            for (int c = 0; c < 3; ++c)
                out.xyz[(static_cast<size_t>(t) * J + k) * 3 + c] =
                    f[static_cast<size_t>(k)][static_cast<size_t>(c)].get<double>();
    }
    return out;
}

}  // namespace

RunFn setup_render(CLI::App& app) {
    struct Options {
        std::string in, out, caption;
        int poses = 8, height = 320;
    };
    auto o = std::make_shared<Options>();
    app.add_option("--in", o->in, "generate's .json, a joints npy [T, 22, 3] or a features npy [T, 263]")
        ->required();
    app.add_option("--out", o->out, "PNG to write: stick figures of frames spread over the clip")->required();
    app.add_option("--poses", o->poses, "How many poses")->capture_default_str()->check(CLI::Range(1, 64));
    app.add_option("--height", o->height, "Image height in pixels")
        ->capture_default_str()
        ->check(CLI::Range(100, 4000));
    app.add_option("--caption", o->caption, "Text above the poses (default: the prompt of a .json)");
    return [o]() {
        const auto& sk = motion::t2m_skeleton();
        const fs::path in(o->in);
        motion::JointPositions joints;
        std::string caption = o->caption;
        if (in.extension() == ".json") {
            joints = read_motion_json(in);
            if (caption.empty()) {
                auto j = nlohmann::json::parse(read_file(in));
                if (j.contains("segments") && j["segments"].is_array() && !j["segments"].empty())
                    caption = j["segments"][0].value("text", "");
            }
        } else if (in.extension() == ".npy") {
            io::NpyHeader h = io::read_npy_header(in);
            joints          = h.shape.size() == 2 ? motion::recover_from_ric(
                                                        io::read_features_npy(in, sk.feature_dim()), sk.n_joints())
                                                  : io::read_joints_npy(in, sk.n_joints());
        } else {
            PF_FAIL_INPUT((Where{o->in, 0, "--in"}), "expected a .json or .npy file");
        }
        PF_EXPECT_INPUT(fs::path(o->out).extension() == ".png", (Where{o->out, 0, "--out"}),
                        "must end in .png");
        io::PoseStripOptions po;
        po.n_poses   = o->poses;
        po.height_px = o->height;
        po.caption   = caption;
        io::write_pose_strip(o->out, joints, sk, po);
        log::info("render", "{}: {} poses of {} frames", o->out, o->poses, joints.n_frames);
        return 0;
    };
}

}  // namespace phasefusion::cli
