// Golden tests against ../shared/golden/hml3d: HumanML3D's process_file and recover_from_ric run
// unchanged on the stored inputs. Tolerances follow golden/README.md section 1.5. Every case listed
// in cases.json is checked, so a replaced golden folder with other cases is checked the same way.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "io/motion_npy.h"
#include "io/npy.h"
#include "motion/hml_features.h"
#include "motion/hml_layout.h"
#include "motion/hml_recover.h"
#include "support/shared_data.h"

namespace phasefusion {
namespace {

using motion::FeatureFrames;
using motion::HmlLayout;
using motion::JointPositions;

const std::string kDir = "golden/hml3d/";

struct Mismatch {
    double max_abs = 0;
    std::string where;
};

// Max abs difference between joint arrays, and where it is.
Mismatch compare_joints(const std::vector<double>& got, const io::NpyArray& want, int n_joints) {
    EXPECT_EQ(got.size(), want.values.size());
    Mismatch m;
    for (size_t i = 0; i < std::min(got.size(), want.values.size()); ++i) {
        double d = std::abs(got[i] - want.values[i]);
        if (!(d <= m.max_abs)) {
            m.max_abs = std::isnan(d) ? INFINITY : d;
            size_t f  = i / (n_joints * 3);
            m.where   = fmt::format("frame {}, joint {}, axis {}: {} vs {}", f, (i / 3) % n_joints,
                                    "xyz"[i % 3], got[i], want.values[i]);
        }
    }
    return m;
}

nlohmann::json load_cases() {
    auto path = test::shared_path(kDir + "cases.json");
    return nlohmann::json::parse(read_file(path));
}

const motion::HmlSkeleton& skeleton_of(const nlohmann::json& c) {
    return c["params"]["feature_dim"].get<int>() == 251 ? motion::kit_skeleton() : motion::t2m_skeleton();
}

class HmlGolden : public ::testing::TestWithParam<std::string> {};

TEST(HmlGoldenCases, ListIsNotEmpty) {
    auto cases = load_cases();
    ASSERT_TRUE(cases.contains("cases"));
    EXPECT_GE(cases["cases"].size(), 5u);
}

TEST(HmlGoldenCases, TargetOffsetsMatchBuiltIn) {
    for (const auto* sk : {&motion::t2m_skeleton(), &motion::kit_skeleton()}) {
        auto offsets =
            io::read_offsets_npy(test::shared_path(kDir + sk->name + "_tgt_offsets.npy"), sk->n_joints());
        for (int j = 0; j < sk->n_joints(); ++j) {
            EXPECT_EQ(offsets[j].x, sk->target_offsets[j].x) << sk->name << " joint " << j;
            EXPECT_EQ(offsets[j].y, sk->target_offsets[j].y) << sk->name << " joint " << j;
            EXPECT_EQ(offsets[j].z, sk->target_offsets[j].z) << sk->name << " joint " << j;
        }
    }
}

TEST(HmlGoldenCases, TargetOffsetsFromSourcePose) {
    // t2m_tgt_offsets = get_offsets_joints(joints_000021[0]) as float32.
    const auto& sk = motion::t2m_skeleton();
    auto a         = io::read_npy(test::shared_path(kDir + "t2m_tgt_source_000021_frame0.npy"));
    ASSERT_EQ(a.shape, (std::vector<size_t>{22, 3}));
    JointPositions pose(1, 22);
    pose.xyz     = a.values;
    auto derived = motion::target_offsets_from_pose(pose, 0, sk);
    for (int j = 0; j < 22; ++j) {
        EXPECT_NEAR(derived[j].x, sk.target_offsets[j].x, 1e-7) << j;
        EXPECT_NEAR(derived[j].y, sk.target_offsets[j].y, 1e-7) << j;
        EXPECT_NEAR(derived[j].z, sk.target_offsets[j].z, 1e-7) << j;
    }
}

TEST_P(HmlGolden, FeaturesUniformGlobalRecover) {
    auto cases                    = load_cases();
    const auto& c                 = cases["cases"][GetParam()];
    const motion::HmlSkeleton& sk = skeleton_of(c);
    const int J                   = sk.n_joints();
    const bool kit                = sk.name == "kit";
    auto file                     = [&](const char* key) {
        return test::shared_path(kDir + c["files"][key]["file"].get<std::string>());
    };

    auto joints = io::read_joints_npy(file("joints"), J);
    auto target =
        io::read_offsets_npy(test::shared_path(kDir + c["params"]["target_offsets"].get<std::string>()), J);
    auto result = motion::extract_hml_features(joints, sk, target);

    if (c.contains("scale_rt")) {
        EXPECT_NEAR(result.scale_rt, c["scale_rt"].get<double>(), 1e-6);
    }
    if (c.contains("floor_height")) {
        EXPECT_NEAR(result.floor_height, c["floor_height"].get<double>(), kit ? 1e-2 : 1e-5);
    }

    // Intermediates.
    double tol_pos = kit ? 1e-2 : 1e-5;
    if (c["files"].contains("uniform")) {
        auto m = compare_joints(result.uniform.xyz, io::read_npy(file("uniform")), J);
        EXPECT_LE(m.max_abs, tol_pos) << "uniform: " << m.where;
        std::cout << GetParam() << " uniform max abs " << m.max_abs << "\n";
    }
    auto mg = compare_joints(result.global.xyz, io::read_npy(file("global")), J);
    EXPECT_LE(mg.max_abs, tol_pos) << "global: " << mg.where;

    // Features: continuous columns within tolerance, contacts exact.
    auto want = io::read_features_npy(file("feats"), sk.feature_dim());
    ASSERT_EQ(want.n_frames, result.features.n_frames);
    HmlLayout layout(J);
    std::vector<double> col_max(layout.dim, 0.0);
    for (int t = 0; t < want.n_frames; ++t)
        for (int k = 0; k < layout.dim; ++k)
            col_max[k] = std::max<double>(col_max[k], std::abs(want.row(t)[k]));
    double worst = 0, worst_rel = 0;
    std::string worst_where;
    int contact_flips = 0;
    for (int t = 0; t < want.n_frames; ++t) {
        for (int k = 0; k < layout.dim; ++k) {
            double d = std::abs(double(result.features.row(t)[k]) - want.row(t)[k]);
            if (k >= layout.foot_contact.begin) {
                contact_flips += d != 0;
                continue;
            }
            double tol = kit ? 1e-4 * std::max(1.0, col_max[k]) : 1e-4;
            if (d / tol > worst_rel) {
                worst_rel   = d / tol;
                worst       = d;
                worst_where = fmt::format("{}, frame {}: {} vs {}", layout.describe_column(k), t,
                                          result.features.row(t)[k], want.row(t)[k]);
            }
        }
    }
    EXPECT_LE(worst_rel, 1.0) << "features: " << worst_where;
    EXPECT_EQ(contact_flips, 0);
    if (c.contains("contacts_sum")) {
        for (int k = 0; k < 4; ++k) {
            double sum = 0;
            for (int t = 0; t < want.n_frames; ++t)
                sum += result.features.row(t)[layout.foot_contact.begin + k];
            EXPECT_EQ(sum, c["contacts_sum"][k].get<double>()) << "contact column " << k;
        }
    }
    std::cout << GetParam() << " features max abs " << worst << " (" << worst_where << "), global max abs "
              << mg.max_abs << "\n";

    // recover_from_ric of the golden features, and end to end from our features.
    auto want_recover = io::read_npy(file("recover"));
    auto m1           = compare_joints(motion::recover_from_ric(want, J).xyz, want_recover, J);
    EXPECT_LE(m1.max_abs, kit ? 1e-3 : 1e-6) << "recover(golden feats): " << m1.where;
    auto m2 = compare_joints(motion::recover_from_ric(result.features, J).xyz, want_recover, J);
    EXPECT_LE(m2.max_abs, kit ? 5e-2 : 2e-4) << "recover(our feats): " << m2.where;
    std::cout << GetParam() << " recover(golden feats) max abs " << m1.max_abs << ", end to end "
              << m2.max_abs << "\n";
}

std::vector<std::string> case_names() {
    std::vector<std::string> names;
    try {
        auto cases = nlohmann::json::parse(read_file(std::string(PF_SHARED_DIR) + "/" + kDir + "cases.json"));
        // Cases without input joints (the official 012314 pair) test recover only, below.
        for (auto& [name, c] : cases["cases"].items())
            if (c["files"].contains("joints")) names.push_back(name);
    } catch (const std::exception&) {
        // ListIsNotEmpty reports the missing folder.
    }
    return names;
}

INSTANTIATE_TEST_SUITE_P(Cases, HmlGolden, ::testing::ValuesIn(case_names()),
                         [](const auto& test_info) { return test_info.param; });
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(HmlGolden);

TEST(HmlGoldenOfficial, Recover012314MatchesNewJoints) {
    auto feats = io::read_features_npy(test::shared_path(kDir + "official_012314_new_joint_vecs.npy"), 263);
    auto want  = io::read_npy(test::shared_path(kDir + "official_012314_new_joints.npy"));
    ASSERT_EQ(want.shape, (std::vector<size_t>{170, 22, 3}));
    auto m = compare_joints(motion::recover_from_ric(feats, 22).xyz, want, 22);
    EXPECT_LE(m.max_abs, 1e-6) << m.where;
    std::cout << "official 012314 recover max abs " << m.max_abs << "\n";
}

}  // namespace
}  // namespace phasefusion
