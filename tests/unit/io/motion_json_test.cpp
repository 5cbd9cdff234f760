#include "io/motion_json.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <random>

#include "core/error.h"
#include "motion/hml_skeleton.h"

namespace phasefusion::io {
namespace {
using nlohmann::json;

motion::JointPositions some_joints(int frames) {
    motion::JointPositions p(frames, 22);
    for (size_t i = 0; i < p.xyz.size(); ++i) p.xyz[i] = 0.001 * static_cast<double>(i % 997) - 0.4;
    return p;
}

TEST(MotionJson, ContactsRoundTripAndMakeItVersionTwo) {
    const int T = 37;
    std::mt19937 rng(5);
    std::vector<uint8_t> contacts(static_cast<size_t>(T) * 4);
    for (auto& c : contacts) c = static_cast<uint8_t>(rng() % 2);
    const auto joints = some_joints(T);
    const json m = json::parse(format_motion_json(joints, motion::t2m_skeleton(), 20, "[]", "{}", &contacts));
    EXPECT_EQ(m["format_version"].get<int>(), 2);
    ASSERT_EQ(m["contacts"].size(), static_cast<size_t>(T));
    for (int t = 0; t < T; ++t) {
        ASSERT_EQ(m["contacts"][t].size(), 4u);
        for (int c = 0; c < 4; ++c)
            EXPECT_EQ(m["contacts"][t][c].get<int>(), contacts[t * 4 + c]) << t << " " << c;
    }
    // The joints are written as before, to 6 decimals.
    for (int t = 0; t < T; ++t)
        for (int j = 0; j < 22; ++j)
            for (int k = 0; k < 3; ++k)
                EXPECT_NEAR(m["joints"][t][j][k].get<double>(),
                            joints.at(t, j).x * (k == 0) + joints.at(t, j).y * (k == 1) +
                                joints.at(t, j).z * (k == 2),
                            5e-7);
}

TEST(MotionJson, WithoutContactsItIsVersionOneWithNoContactsKey) {
    const std::string a = format_motion_json(some_joints(3), motion::t2m_skeleton(), 20, "[]", "{}");
    const json m        = json::parse(a);
    EXPECT_EQ(m["format_version"].get<int>(), 1);
    EXPECT_FALSE(m.contains("contacts"));
    EXPECT_EQ(a.rfind("{\"format\": \"phasefusion-motion\", \"format_version\": 1, \"fps\": 20,", 0), 0u);
    const std::vector<uint8_t> wrong(11);
    EXPECT_THROW(format_motion_json(some_joints(3), motion::t2m_skeleton(), 20, "[]", "{}", &wrong), Error);
}

}  // namespace
}  // namespace phasefusion::io
