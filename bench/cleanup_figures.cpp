// The pictures of docs/cleanup.md: the left foot's toe height and speed against time for a
// generated walk before and after the clean-up, beside a real walk (an imported dataset's clip).
//   build/bench/cleanup_figures --real DATASET/new_joints/ID.npy --out docs/figures
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "io/line_plot.h"
#include "io/motion_npy.h"
#include "model/model_file.h"
#include "model/text_to_motion.h"

using namespace phasefusion;
namespace fs = std::filesystem;

namespace {

constexpr int kLeftToe = 10;
constexpr double kFps  = 20;

std::vector<double> seconds(int n) {
    std::vector<double> x(n);
    for (int t = 0; t < n; ++t) x[t] = t / kFps;
    return x;
}

std::vector<double> height(const motion::JointPositions& p) {
    std::vector<double> y(p.n_frames);
    for (int t = 0; t < p.n_frames; ++t) y[t] = p.at(t, kLeftToe).y * 100;
    return y;
}

std::vector<double> speed(const motion::JointPositions& p) {
    std::vector<double> y(p.n_frames, NAN);
    for (int t = 1; t < p.n_frames; ++t) {
        const motion::Vec3 d = p.at(t, kLeftToe) - p.at(t - 1, kLeftToe);
        y[t]                 = std::hypot(d.x, d.z) * kFps;
    }
    return y;
}

}  // namespace

int main(int argc, char** argv) {
    fs::path real_path, out_dir;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--real" && i + 1 < argc) {
            real_path = argv[++i];
        } else if (a == "--out" && i + 1 < argc) {
            out_dir = argv[++i];
        } else {
            std::fprintf(
                stderr,
                "usage: cleanup_figures --real DATASET/new_joints/ID.npy --out DIR\n"
                "  writes DIR/cleanup_toe_height.png and DIR/cleanup_toe_speed.png: the left toe of "
                "\"a person walks forward\" (seed 1, 4 s) before and after the clean-up, beside the real "
                "clip\n");
            return a == "--help" ? 0 : 2;
        }
    }
    if (real_path.empty() || out_dir.empty()) {
        std::fprintf(stderr, "cleanup_figures: --real and --out are required (--help)\n");
        return 2;
    }
    const auto gen = model::TextToMotion::load(model::default_model_path());
    const model::GeneratedMotion m =
        gen.generate(model::GenerateRequest::single("a person walks forward", 80, 1));
    motion::JointPositions real = io::read_joints_npy(real_path, 22);
    if (real.n_frames > 80) {
        real.n_frames = 80;
        real.xyz.resize(80 * 22 * 3);
    }
    const io::Rgb grey{150, 150, 150}, red{214, 39, 40}, blue{31, 119, 180};
    const std::string real_name = "real walk";
    io::write_line_plot(out_dir / "cleanup_toe_height.png",
                        {{real_name, seconds(real.n_frames), height(real), grey},
                         {"generated, raw", seconds(m.raw_joints.n_frames), height(m.raw_joints), red},
                         {"generated, cleaned", seconds(m.joints.n_frames), height(m.joints), blue}},
                        "Left toe height: \"a person walks forward\", seed 1", "seconds",
                        "cm above the floor");
    io::write_line_plot(out_dir / "cleanup_toe_speed.png",
                        {{real_name, seconds(real.n_frames), speed(real), grey},
                         {"generated, raw", seconds(m.raw_joints.n_frames), speed(m.raw_joints), red},
                         {"generated, cleaned", seconds(m.joints.n_frames), speed(m.joints), blue}},
                        "Left toe speed across the floor", "seconds", "m/s");
    std::printf("%s\n%s\n", (out_dir / "cleanup_toe_height.png").c_str(),
                (out_dir / "cleanup_toe_speed.png").c_str());
    return 0;
}
