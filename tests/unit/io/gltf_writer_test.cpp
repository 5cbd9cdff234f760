// The .glb writer (issue 31/32): read back with a minimal glTF reader written here from the spec,
// posed by its own forward kinematics, against positions worked out by hand.
#include "io/gltf_writer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

namespace phasefusion::io {
namespace {
using motion::Quat;
using motion::Vec3;
using nlohmann::json;

struct Glb {
    uint32_t version = 0, length = 0;
    json doc;
    std::string bin;
};

uint32_t u32(const std::string& s, size_t at) {
    uint32_t v = 0;
    std::memcpy(&v, s.data() + at, 4);
    return v;
}

Glb parse(const std::string& bytes) {
    Glb g;
    EXPECT_GE(bytes.size(), 28u);
    EXPECT_EQ(bytes.substr(0, 4), "glTF");
    g.version               = u32(bytes, 4);
    g.length                = u32(bytes, 8);
    const uint32_t json_len = u32(bytes, 12);
    EXPECT_EQ(bytes.substr(16, 4), "JSON");
    EXPECT_EQ(json_len % 4, 0u);
    g.doc                  = json::parse(bytes.substr(20, json_len));
    const size_t bin_at    = 20 + json_len;
    const uint32_t bin_len = u32(bytes, bin_at);
    EXPECT_EQ(bytes.substr(bin_at + 4, 4), std::string("BIN\0", 4));
    EXPECT_EQ(bin_len % 4, 0u);
    g.bin = bytes.substr(bin_at + 8, bin_len);
    EXPECT_EQ(bin_at + 8 + bin_len, bytes.size());
    return g;
}

// Accessor `index` as floats, checked against its declared type's width.
std::vector<float> floats(const Glb& g, int index, int width) {
    const json& a = g.doc["accessors"][static_cast<size_t>(index)];
    EXPECT_EQ(a["componentType"], 5126);
    const int w = a["type"] == "SCALAR" ? 1 : a["type"] == "VEC3" ? 3 : a["type"] == "VEC4" ? 4 : 16;
    EXPECT_EQ(w, width);
    const json& v       = g.doc["bufferViews"][a["bufferView"].get<size_t>()];
    const size_t offset = v["byteOffset"].get<size_t>() + a.value("byteOffset", size_t{0});
    const size_t n      = a["count"].get<size_t>() * static_cast<size_t>(w);
    EXPECT_LE(offset + n * 4, v["byteOffset"].get<size_t>() + v["byteLength"].get<size_t>());
    std::vector<float> out(n);
    std::memcpy(out.data(), g.bin.data() + offset, n * 4);
    return out;
}

Quat about_z(double degrees) {
    const double h = degrees * M_PI / 360;
    return {std::cos(h), 0, 0, std::sin(h)};
}

// A three-joint chain standing up, then its root moved and turned a quarter about Z with its middle
// joint turned another quarter, then the first frame's rotations as negated quaternions.
SkeletonAnimation chain() {
    SkeletonAnimation a;
    a.joint_names = {"root", "mid", "tip"};
    a.parents     = {-1, 0, 1};
    a.rest        = {{0, 0, 0}, {0, 1, 0}, {0, 1, 0}};
    a.root        = {{0, 1, 0}, {1, 1, 0}, {1, 1, 0}};
    const Quat id{1, 0, 0, 0}, q = about_z(90), neg{-q.w, -q.x, -q.y, -q.z};
    a.local = {id, id, id, q, q, id, neg, neg, id};
    a.fps   = 10;
    return a;
}

Quat as_quat(const float* xyzw) {
    return {xyzw[3], xyzw[0], xyzw[1], xyzw[2]};
}

TEST(GltfWriter, ReadsBackAsTheSkeletonPosedByHand) {
    const Glb g = parse(format_glb(chain(), R"({"request": {"text": "a test"}})", "phasefusion test"));
    EXPECT_EQ(g.version, 2u);
    EXPECT_EQ(g.doc["asset"]["version"], "2.0");
    EXPECT_EQ(g.doc["asset"]["extras"]["request"]["text"], "a test");
    ASSERT_EQ(g.doc["nodes"].size(), 3u);
    EXPECT_EQ(g.doc["nodes"][0]["name"], "root");
    EXPECT_EQ(g.doc["nodes"][0]["children"], json::array({1}));
    EXPECT_EQ(g.doc["nodes"][1]["children"], json::array({2}));
    EXPECT_EQ(g.doc["scenes"][0]["nodes"], json::array({0}));
    ASSERT_EQ(g.doc["skins"].size(), 1u);
    EXPECT_EQ(g.doc["skins"][0]["joints"], json::array({0, 1, 2}));

    // Sampler outputs by target.
    const json& anim = g.doc["animations"][0];
    std::vector<int> rot_out(3, -1);
    int root_out = -1, input = -1;
    for (const auto& ch : anim["channels"]) {
        const json& s = anim["samplers"][ch["sampler"].get<size_t>()];
        EXPECT_EQ(s["interpolation"], "LINEAR");
        input        = s["input"];
        const int n  = ch["target"]["node"];
        const auto p = ch["target"]["path"].get<std::string>();
        if (p == "rotation") rot_out[static_cast<size_t>(n)] = s["output"];
        if (p == "translation") {
            EXPECT_EQ(n, 0);
            root_out = s["output"];
        }
    }
    ASSERT_GE(root_out, 0);
    for (int o : rot_out) ASSERT_GE(o, 0);
    const std::vector<float> t = floats(g, input, 1);
    ASSERT_EQ(t.size(), 3u);
    EXPECT_FLOAT_EQ(t[1], 0.1f);  // seconds at 10 fps
    EXPECT_EQ(g.doc["accessors"][static_cast<size_t>(input)]["max"][0].get<double>(),
              static_cast<double>(t[2]));

    const std::vector<float> root = floats(g, root_out, 3);
    std::vector<std::vector<float>> rot;
    for (int o : rot_out) rot.push_back(floats(g, o, 4));
    const Vec3 expected[3][3] = {{{0, 1, 0}, {0, 2, 0}, {0, 3, 0}},
                                 {{1, 1, 0}, {0, 1, 0}, {0, 0, 0}},
                                 {{1, 1, 0}, {0, 1, 0}, {0, 0, 0}}};
    for (size_t f = 0; f < 3; ++f) {
        const Vec3 p0{root[f * 3], root[f * 3 + 1], root[f * 3 + 2]};
        const Quat g0     = as_quat(&rot[0][f * 4]);
        const Vec3 p1     = p0 + motion::qrot(g0, Vec3{g.doc["nodes"][1]["translation"][0],
                                                   g.doc["nodes"][1]["translation"][1],
                                                   g.doc["nodes"][1]["translation"][2]});
        const Quat g1     = motion::qmul(g0, as_quat(&rot[1][f * 4]));
        const Vec3 p2     = p1 + motion::qrot(g1, Vec3{0, 1, 0});
        const Vec3 got[3] = {p0, p1, p2};
        for (int j = 0; j < 3; ++j) {
            EXPECT_NEAR(got[j].x, expected[f][j].x, 1e-6) << "frame " << f << " joint " << j;
            EXPECT_NEAR(got[j].y, expected[f][j].y, 1e-6) << "frame " << f << " joint " << j;
            EXPECT_NEAR(got[j].z, expected[f][j].z, 1e-6) << "frame " << f << " joint " << j;
        }
    }
    // The negated quaternions of frame 2 are written in frame 1's hemisphere: linear interpolation
    // between them must not swing the long way round.
    for (size_t j = 0; j < 3; ++j) {
        const float* a = &rot[j][4];
        const float* b = &rot[j][8];
        EXPECT_GT(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3], 0.99f) << "joint " << j;
    }
}

TEST(GltfWriter, InverseBindMatricesUndoTheRestPose) {
    const Glb g                  = parse(format_glb(chain(), "{}", "phasefusion test"));
    const std::vector<float> ibm = floats(g, g.doc["skins"][0]["inverseBindMatrices"].get<int>(), 16);
    // Rest positions (node translations from the root, no rotations): (0,1,0), (0,2,0), (0,3,0).
    for (int j = 0; j < 3; ++j) {
        const float* m = &ibm[static_cast<size_t>(j) * 16];
        EXPECT_FLOAT_EQ(m[0], 1);
        EXPECT_FLOAT_EQ(m[5], 1);
        EXPECT_FLOAT_EQ(m[10], 1);
        EXPECT_FLOAT_EQ(m[15], 1);
        EXPECT_FLOAT_EQ(m[12], 0);  // column-major: the translation is elements 12-14
        EXPECT_FLOAT_EQ(m[13], -(static_cast<float>(j) + 1.0f));
        EXPECT_FLOAT_EQ(m[14], 0);
    }
}

TEST(GltfWriter, TheLengthFieldsAddUp) {
    const std::string bytes = format_glb(chain(), "{}", "phasefusion test");
    const Glb g             = parse(bytes);
    EXPECT_EQ(g.length, bytes.size());
    EXPECT_EQ(bytes.size() % 4, 0u);
    EXPECT_EQ(g.doc["buffers"][0]["byteLength"].get<size_t>(), g.bin.size());
}

}  // namespace
}  // namespace phasefusion::io
