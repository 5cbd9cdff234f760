// Control through `generate` with the bundled model (issue 33's contract): --path FILE.json starts
// the take at the first point facing the second and ends it at the last, near the polyline all the
// way; --keyframe FRAME:FILE.npy[:FRAME] meets that pose at that frame on the take's root and
// heading; --arrive ends at the spot. Measured on the output files, not on the code that made them.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "cli_run.h"
#include "core/atomic_file.h"
#include "io/npy.h"
#include "support/temp_dir.h"

namespace phasefusion::test {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

struct Xz {
    double x, z;
};

double to_segment(Xz p, Xz a, Xz b) {
    const double dx = b.x - a.x, dz = b.z - a.z;
    const double w = std::clamp(((p.x - a.x) * dx + (p.z - a.z) * dz) / (dx * dx + dz * dz), 0.0, 1.0);
    return std::hypot(p.x - a.x - w * dx, p.z - a.z - w * dz);
}

double to_polyline(Xz p, const std::vector<Xz>& pts) {
    double best = 1e9;
    for (size_t i = 1; i < pts.size(); ++i) best = std::min(best, to_segment(p, pts[i - 1], pts[i]));
    return best;
}

Xz root_of(const json& m, size_t t) {
    return {m["joints"][t][0][0].get<double>(), m["joints"][t][0][2].get<double>()};
}

// The hips' and shoulders' right-minus-left vector, turned a quarter to the front: where it faces.
double facing(const json& m, size_t t) {
    auto c          = [&](int j, int k) { return m["joints"][t][j][k].get<double>(); };
    const double rx = c(2, 0) - c(1, 0) + c(17, 0) - c(16, 0), rz = c(2, 2) - c(1, 2) + c(17, 2) - c(16, 2);
    return std::atan2(rz, -rx);
}

RunResult generate(const std::vector<std::string>& extra) {
    std::vector<std::string> a = {"generate", "a person walks forward", "--seed", "1", "--threads",
                                  "1",        "--no-progress"};
    a.insert(a.end(), extra.begin(), extra.end());
    return run(a, 120);
}

TEST(Control, APathIsFollowedFromItsFirstPointToItsLast) {
    TempDir dir;
    const std::vector<Xz> pts = {{0, 0}, {0, 4}, {4, 4}, {4, 0}};
    write_file_atomic(dir / "path.json", R"({"points": [[0, 0], [0, 4], [4, 4], [4, 0]]})");
    const fs::path out = dir / "p.json";
    const RunResult r  = generate({"--path", (dir / "path.json").string(), "-o", out.string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json m   = json::parse(read_file(out));
    const size_t T = m["joints"].size();
    ASSERT_GT(T, 150u);  // 12 m at a walk's 1.1-1.3 m/s: about 10 s at 20 fps
    EXPECT_LT(T, 260u);
    double sum = 0, worst = 0;
    for (size_t t = 0; t < T; ++t) {
        const double d = to_polyline(root_of(m, t), pts);
        sum += d;
        worst = std::max(worst, d);
    }
    EXPECT_LT(sum / static_cast<double>(T), 0.05);
    EXPECT_LT(worst, 0.2);
    EXPECT_LT(std::hypot(root_of(m, 0).x, root_of(m, 0).z), 0.03);
    EXPECT_LT(std::hypot(root_of(m, T - 1).x - 4, root_of(m, T - 1).z), 0.05);
    // Facing the second point (+Z) at the start within 20 degrees (a walk sways its hips).
    EXPECT_LT(std::abs(std::remainder(facing(m, 0), 2 * M_PI)), 0.35);
    EXPECT_EQ(m["provenance"]["request"]["path"]["points"].size(), 4u);
}

TEST(Control, GivenTimesSetTheTakesLength) {
    TempDir dir;
    write_file_atomic(dir / "path.json", R"({"points": [[0, 0], [0, 3], [3, 3]], "times": [0, 3, 6]})");
    const fs::path out = dir / "p.json";
    const RunResult r  = generate({"--path", (dir / "path.json").string(), "-o", out.string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json m = json::parse(read_file(out));
    EXPECT_EQ(m["joints"].size(), 121u);  // 6 s at 20 fps, both ends
    const Xz mid = root_of(m, 60);
    EXPECT_LT(std::hypot(mid.x, mid.z - 3), 0.25);  // at the corner at 3 s (rounded by about 0.1 m)
}

TEST(Control, AKeyframesPoseIsMetAtItsFrame) {
    TempDir dir;
    const fs::path pose = dir / "arms.npy";
    ASSERT_EQ(run({"generate", "a person raises both arms", "--seconds", "3", "--seed", "2", "--threads", "1",
                   "--no-progress", "-o", (dir / "arms.json").string(), "--joints", pose.string()},
                  120)
                  .exit_code,
              0);
    const fs::path out = dir / "k.json";
    const RunResult r =
        generate({"--seconds", "5", "--keyframe", "50:" + pose.string() + ":40", "-o", out.string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json m         = json::parse(read_file(out));
    const io::NpyArray k = io::read_npy(pose);
    ASSERT_EQ(k.shape.size(), 3u);
    auto key = [&](int j, int c) { return k.values[static_cast<size_t>((40 * 22 + j) * 3 + c)]; };
    // The key placed on the take: its root over the take's root, turned to the take's facing.
    auto key_facing = [&] {
        const double rx = key(2, 0) - key(1, 0) + key(17, 0) - key(16, 0),
                     rz = key(2, 2) - key(1, 2) + key(17, 2) - key(16, 2);
        return std::atan2(rz, -rx);
    };
    const double theta = facing(m, 50) - key_facing(), c = std::cos(theta), s = std::sin(theta);
    const Xz at  = root_of(m, 50);
    double worst = 0;
    for (int j = 0; j < 22; ++j) {
        const double dx = key(j, 0) - key(0, 0), dz = key(j, 2) - key(0, 2);
        const double x = at.x + dx * c + dz * s, z = at.z - dx * s + dz * c;
        const auto& p = m["joints"][50][j];
        worst = std::max(worst, std::hypot(std::hypot(p[0].get<double>() - x, p[1].get<double>() - key(j, 1)),
                                           p[2].get<double>() - z));
    }
    EXPECT_LT(worst, 1e-3);  // the JSON's 6 decimals and float32 npy round to micrometres
    // Away from the key the walk is the walk without it, on the key's bones (millimetres apart);
    // at the key it is not.
    const fs::path plain = dir / "plain.json";
    ASSERT_EQ(generate({"--seconds", "5", "-o", plain.string()}).exit_code, 0);
    const json w = json::parse(read_file(plain));
    auto gap     = [&](int t) {
        double g = 0;
        for (int j = 0; j < 22; ++j)
            for (int axis = 0; axis < 3; ++axis)
                g = std::max(g, std::abs(m["joints"][t][j][axis].get<double>() -
                                             w["joints"][t][j][axis].get<double>()));
        return g;
    };
    EXPECT_LT(gap(0), 0.03);
    EXPECT_LT(gap(99), 0.03);
    EXPECT_GT(gap(50), 0.1);
}

TEST(Control, ArriveEndsAtTheSpotAndBadControlIsRefusedByName) {
    TempDir dir;
    const fs::path out = dir / "a.json";
    const RunResult r  = generate({"--arrive", "2,5", "-o", out.string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json m = json::parse(read_file(out));
    const Xz end = root_of(m, m["joints"].size() - 1);
    EXPECT_LT(std::hypot(end.x - 2, end.z - 5), 0.05);

    write_file_atomic(dir / "bad.json", R"({"points": [[0, 0], [0, 0]]})");
    const RunResult bad = generate({"--path", (dir / "bad.json").string(), "-o", out.string()});
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_NE(bad.err.find("points[1]"), std::string::npos) << bad.err;
    const RunResult loop = generate({"--arrive", "2,5", "--loop", "-o", out.string()});
    EXPECT_EQ(loop.exit_code, 2);
    EXPECT_NE(loop.err.find("cannot be combined"), std::string::npos) << loop.err;
    const RunResult late =
        generate({"--seconds", "2", "--keyframe", "90:" + (dir / "none.npy").string(), "-o", out.string()});
    EXPECT_EQ(late.exit_code, 2);
}

}  // namespace
}  // namespace phasefusion::test
