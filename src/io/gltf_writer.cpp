#include "io/gltf_writer.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "motion/rigid_fit.h"

namespace phasefusion::io {
namespace {
using nlohmann::json;

constexpr uint32_t kGlbMagic  = 0x46546C67;  // "glTF"
constexpr uint32_t kChunkJson = 0x4E4F534A;  // "JSON"
constexpr uint32_t kChunkBin  = 0x004E4942;  // "BIN\0"
constexpr int kFloat          = 5126;        // accessor componentType

// The binary buffer, built one block at a time; each block is a bufferView of float32.
class BinaryBuffer {
  public:
    // A new bufferView over `values`; returns its index.
    int add_view(const std::vector<float>& values, json& views) {
        const size_t offset = bytes_.size();
        bytes_.resize(offset + values.size() * sizeof(float));
        std::memcpy(bytes_.data() + offset, values.data(), values.size() * sizeof(float));
        views.push_back(
            {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", values.size() * sizeof(float)}});
        return static_cast<int>(views.size()) - 1;
    }
    const std::string& bytes() const { return bytes_; }

  private:
    std::string bytes_;
};

json accessor(int view, size_t byte_offset, size_t count, const char* type) {
    return {{"bufferView", view},
            {"byteOffset", byte_offset},
            {"componentType", kFloat},
            {"count", count},
            {"type", type}};
}

void put_u32(std::string& out, uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}

void check(const SkeletonAnimation& a) {
    const size_t J = a.joint_names.size(), T = a.root.size();
    if (J == 0 || a.parents.size() != J || a.rest.size() != J || a.local.size() != T * J || T == 0 ||
        !(a.fps > 0))
        throw_internal(SourceLocation::current(), "format_glb: inconsistent skeleton animation sizes");
    for (size_t j = 0; j < J; ++j)
        if (a.parents[j] >= static_cast<int>(j) || (j > 0 && a.parents[j] < 0) ||
            (j == 0 && a.parents[j] != -1))
            throw_internal(SourceLocation::current(), "format_glb: joints must come after their parents");
}

// Each joint's position in the rest pose (the root at its first frame's place).
std::vector<motion::Vec3> rest_positions(const SkeletonAnimation& a) {
    std::vector<motion::Vec3> p(a.parents.size());
    p[0] = a.root[0];
    for (size_t j = 1; j < p.size(); ++j) p[j] = p[static_cast<size_t>(a.parents[j])] + a.rest[j];
    return p;
}

}  // namespace

SkeletonAnimation animation_from_joints(const motion::JointPositions& joints,
                                        const motion::HmlSkeleton& skeleton, double fps) {
    const motion::RigidFit fit = motion::fit_rigid_skeleton(joints, skeleton);
    SkeletonAnimation a;
    a.joint_names = skeleton.joint_names;
    a.parents     = skeleton.parents;
    a.rest        = fit.rest;
    a.root        = fit.root;
    a.local       = motion::local_rotations(fit, skeleton);
    a.fps         = fps;
    return a;
}

std::string format_glb(const SkeletonAnimation& a, const std::string& extras_json,
                       const std::string& generator) {
    check(a);
    const size_t J = a.joint_names.size(), T = a.root.size();
    json views = json::array(), accessors = json::array(), nodes = json::array();

    BinaryBuffer bin;
    // Inverse bind matrices: the rest pose has no rotations, so each is a translation by minus the
    // joint's rest position (column-major).
    const std::vector<motion::Vec3> rest_at = rest_positions(a);
    std::vector<float> ibm;
    for (size_t j = 0; j < J; ++j) {
        const float m[16] = {1,
                             0,
                             0,
                             0,
                             0,
                             1,
                             0,
                             0,
                             0,
                             0,
                             1,
                             0,
                             static_cast<float>(-rest_at[j].x),
                             static_cast<float>(-rest_at[j].y),
                             static_cast<float>(-rest_at[j].z),
                             1};
        ibm.insert(ibm.end(), m, m + 16);
    }
    accessors.push_back(accessor(bin.add_view(ibm, views), 0, J, "MAT4"));

    std::vector<float> times(T);
    for (size_t t = 0; t < T; ++t) times[t] = static_cast<float>(static_cast<double>(t) / a.fps);
    json time_acc   = accessor(bin.add_view(times, views), 0, T, "SCALAR");
    time_acc["min"] = {times.front()};
    time_acc["max"] = {times.back()};
    accessors.push_back(time_acc);
    const int time_index = 1;

    std::vector<float> root(T * 3);
    for (size_t t = 0; t < T; ++t) {
        root[t * 3 + 0] = static_cast<float>(a.root[t].x);
        root[t * 3 + 1] = static_cast<float>(a.root[t].y);
        root[t * 3 + 2] = static_cast<float>(a.root[t].z);
    }
    accessors.push_back(accessor(bin.add_view(root, views), 0, T, "VEC3"));
    const int root_index = 2;

    // Rotations joint by joint, each joint's frames contiguous: (x, y, z, w), normalised, and kept in
    // one hemisphere from frame to frame so that linear interpolation takes the short way.
    std::vector<float> rot(J * T * 4);
    for (size_t j = 0; j < J; ++j) {
        motion::Quat prev{1, 0, 0, 0};
        for (size_t t = 0; t < T; ++t) {
            motion::Quat q = a.local[t * J + j];
            const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
            if (!(n > 0) || !std::isfinite(n))
                throw_internal(SourceLocation::current(), "format_glb: a rotation is not finite");
            q = {q.w / n, q.x / n, q.y / n, q.z / n};
            if (t > 0 && q.w * prev.w + q.x * prev.x + q.y * prev.y + q.z * prev.z < 0)
                q = {-q.w, -q.x, -q.y, -q.z};
            prev       = q;
            float* out = &rot[(j * T + t) * 4];
            out[0]     = static_cast<float>(q.x);
            out[1]     = static_cast<float>(q.y);
            out[2]     = static_cast<float>(q.z);
            out[3]     = static_cast<float>(q.w);
        }
    }
    const int rot_view = bin.add_view(rot, views);
    json samplers = json::array(), channels = json::array();
    for (size_t j = 0; j < J; ++j) {
        accessors.push_back(accessor(rot_view, j * T * 4 * sizeof(float), T, "VEC4"));
        samplers.push_back(
            {{"input", time_index}, {"output", accessors.size() - 1}, {"interpolation", "LINEAR"}});
        channels.push_back(
            {{"sampler", samplers.size() - 1}, {"target", {{"node", j}, {"path", "rotation"}}}});
    }
    samplers.push_back({{"input", time_index}, {"output", root_index}, {"interpolation", "LINEAR"}});
    channels.push_back(
        {{"sampler", samplers.size() - 1}, {"target", {{"node", 0}, {"path", "translation"}}}});

    std::vector<json> children(J, json::array());
    for (size_t j = 1; j < J; ++j) children[static_cast<size_t>(a.parents[j])].push_back(j);
    for (size_t j = 0; j < J; ++j) {
        const motion::Vec3 tr = j == 0 ? a.root[0] : a.rest[j];
        json node             = {{"name", a.joint_names[j]}, {"translation", {tr.x, tr.y, tr.z}}};
        if (!children[j].empty()) node["children"] = children[j];
        nodes.push_back(node);
    }
    json joints = json::array();
    for (size_t j = 0; j < J; ++j) joints.push_back(j);

    json doc = {
        {"asset", {{"version", "2.0"}, {"generator", generator}, {"extras", json::parse(extras_json)}}},
        {"scene", 0},
        {"scenes", {{{"nodes", {0}}}}},
        {"nodes", nodes},
        {"skins", {{{"name", "skeleton"}, {"joints", joints}, {"skeleton", 0}, {"inverseBindMatrices", 0}}}},
        {"animations", {{{"name", "motion"}, {"samplers", samplers}, {"channels", channels}}}},
        {"accessors", accessors},
        {"bufferViews", views},
        {"buffers", {{{"byteLength", bin.bytes().size()}}}},
    };
    std::string text = doc.dump(-1, ' ', false, json::error_handler_t::replace);
    while (text.size() % 4) text.push_back(' ');
    std::string data = bin.bytes();
    while (data.size() % 4) data.push_back('\0');

    const size_t total = 12 + 8 + text.size() + 8 + data.size();
    if (total > std::numeric_limits<uint32_t>::max())
        throw Error(ErrorKind::BadInput, {}, "the motion is too long for one .glb file (4 GiB)");
    std::string out;
    out.reserve(total);
    put_u32(out, kGlbMagic);
    put_u32(out, 2);
    put_u32(out, static_cast<uint32_t>(total));
    put_u32(out, static_cast<uint32_t>(text.size()));
    put_u32(out, kChunkJson);
    out += text;
    put_u32(out, static_cast<uint32_t>(data.size()));
    put_u32(out, kChunkBin);
    out += data;
    return out;
}

}  // namespace phasefusion::io
