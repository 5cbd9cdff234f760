#include <filesystem>
#include <nlohmann/json.hpp>

#include "command.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/log.h"
#include "io/bvh_writer.h"
#include "io/gltf_writer.h"
#include "io/joints_to_bvh.h"
#include "io/motion_npy.h"
#include "io/npy.h"
#include "motion/hml_recover.h"
#include "motion/hml_skeleton.h"

extern const char* const kPhasefusionVersion;

namespace phasefusion::cli {
namespace fs = std::filesystem;

RunFn setup_export(CLI::App& app) {
    struct Options {
        std::string in, out, skeleton = "t2m", units = "cm";
        double fps = 0;
    };
    auto o = std::make_shared<Options>();
    app.add_option("--in", o->in, "Features npy [T, 263|251] or joint positions npy [T, J, 3]")->required();
    app.add_option("-o,--out", o->out, "File to write: OUT.glb (glTF 2.0, metres), else a BVH")->required();
    app.add_option("--skeleton", o->skeleton, "Skeleton: t2m or kit")->capture_default_str();
    app.add_option("--fps", o->fps, "Frame rate of the motion (default: the skeleton's, 20 for t2m)")
        ->check(CLI::Range(1.0, 1000.0));
    app.add_option("--units", o->units, "BVH length unit: cm or m")
        ->capture_default_str()
        ->check(CLI::IsMember({"cm", "m"}));
    return [o]() {
        const std::string ext = fs::path(o->out).extension().string();
        const auto& sk        = motion::skeleton_by_name(o->skeleton);
        io::NpyHeader header  = io::read_npy_header(o->in);
        motion::JointPositions joints;
        if (header.shape.size() == 2) {
            joints = motion::recover_from_ric(io::read_features_npy(o->in, sk.feature_dim()), sk.n_joints());
        } else {
            joints = io::read_joints_npy(o->in, sk.n_joints());
        }
        // KIT joints are millimetres; the BVH unit is chosen independently.
        double metres_per_unit = sk.units == "mm" ? 0.001 : 1.0;
        for (double& v : joints.xyz) v *= metres_per_unit;
        io::JointsToBVHOptions options;
        options.fps             = o->fps > 0 ? o->fps : sk.fps;
        options.units_per_metre = o->units == "cm" ? 100.0 : 1.0;
        // Only the file asked for is made; a fit that fails names the input either way.
        try {
            if (ext == ".glb") {
                // glTF is metres whatever --units says (the spec's unit): the joints are metres here.
                const std::string extras = fmt::format(R"({{"source": {}}})", nlohmann::json(o->in).dump());
                write_file_atomic(o->out,
                                  io::format_glb(io::animation_from_joints(joints, sk, options.fps), extras,
                                                 std::string("phasefusion ") + kPhasefusionVersion));
            } else {
                io::write_bvh(o->out, io::joints_to_bvh(joints, sk, options));
            }
        } catch (Error& e) {
            e.set_file_if_empty(o->in);
            throw;
        }
        log::info("export", "{}: {} frames at {} fps, {} joints", o->out, joints.n_frames, options.fps,
                  sk.n_joints());
        return 0;
    };
}

}  // namespace phasefusion::cli
