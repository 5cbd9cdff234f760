// Control (model/motion_control.h) on the bundled model, one JSON object (docs/control.md):
//  - paths: a 4 m square, a circle of radius 3 m and an S-curve, walked and run, seeds 1-3, without
//    times and with times: the root's mean and max distance from the polyline, the time it reaches
//    the end against the take's (or the requested) end, the contact-foot speed against the same
//    prompt and seed walked straight for as long, the root's heading change against the path's;
//  - keyframes: a pose from another take met in a walk: the pose error at the frame, the jerk
//    around it against the same take without the key.
// --figures DIR also writes DIR/control_{square,circle,s_curve}_{walk,run}.png (from above, poses).
//   build/bench/bench_control [--quick] [--figures docs/figures]
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eval/foot_metrics.h"
#include "eval/join_metrics.h"
#include "eval/motion_smoothness.h"
#include "io/cairo_canvas.h"
#include "io/motion_npy.h"
#include "io/pose_strip.h"
#include "model/model_file.h"
#include "model/text_to_motion.h"
#include "motion/facing.h"
#include "motion/hml_skeleton.h"
#include "rig/floor_path.h"
#include "rig/keyframe_warp.h"
#include "rig/path_following.h"
#include "timing.h"

using namespace phasefusion;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

struct NamedPath {
    std::string name;
    std::vector<std::array<double, 2>> points;
};

std::vector<NamedPath> test_paths() {
    NamedPath square{"square", {{0, 0}, {0, 4}, {4, 4}, {4, 0}, {0, 0}}};
    NamedPath circle{"circle", {}};
    for (int k = 0; k <= 64; ++k) {  // radius 3 about (-3, 0), from the origin heading +Z, turning left
        const double a = 2 * M_PI * k / 64;
        circle.points.push_back({-3 + 3 * std::cos(a), 3 * std::sin(a)});
    }
    NamedPath s_curve{"s_curve", {}};
    for (int k = 0; k <= 32; ++k) {  // two half circles of radius 2: left, then right
        const double a = M_PI * k / 32;
        s_curve.points.push_back({-2 + 2 * std::cos(a), 2 * std::sin(a)});
    }
    for (int k = 1; k <= 32; ++k) {
        const double a = M_PI * k / 32;
        s_curve.points.push_back({-6 + 2 * std::cos(a), -2 * std::sin(a)});
    }
    // The S above starts heading +Z from (0, 0); its second half runs back towards -Z.
    return {square, circle, s_curve};
}

std::vector<rig::FloorPoint> floor_points(const NamedPath& p) {
    std::vector<rig::FloorPoint> out;
    for (const auto& q : p.points) out.push_back({q[0], q[1]});
    return out;
}

double polyline_length(const std::vector<rig::FloorPoint>& p) {
    double s = 0;
    for (size_t i = 1; i < p.size(); ++i) s += std::hypot(p[i].x - p[i - 1].x, p[i].z - p[i - 1].z);
    return s;
}

// The root's direction of travel turned through over the take, degrees (rig::measure_travel).
double travel_turn_deg(const motion::JointPositions& j, double fps) {
    const rig::RootTravel r = rig::measure_travel(j, fps);
    return (r.heading.back() - r.heading.front()) * 180 / M_PI;
}

// The hips' and shoulders' facing turned through from the first frame to the last, degrees.
double body_turn_deg(const motion::JointPositions& j) {
    const std::vector<double> f = motion::facing_angles(j.xyz, j.n_frames, j.n_joints);
    return (f.back() - f.front()) * 180 / M_PI;
}

double path_turn_deg(const std::vector<rig::FloorPoint>& p) {
    const rig::FloorCurve c = rig::FloorCurve::from_points(p);
    return (c.heading_at(c.length()) - c.heading_at(0)) * 180 / M_PI;
}

json measure_path(const model::GeneratedMotion& m, const std::vector<rig::FloorPoint>& pts, double fps) {
    const int T = m.joints.n_frames;
    double sum = 0, worst = 0;
    int reached = -1;
    for (int t = 0; t < T; ++t) {
        const motion::Vec3 r = m.joints.at(t, 0);
        const double d       = rig::distance_to_polyline({r.x, r.z}, pts);
        sum += d;
        worst = std::max(worst, d);
        // After half the take: a closed path ends where it starts.
        if (reached < 0 && 2 * t >= T && std::hypot(r.x - pts.back().x, r.z - pts.back().z) < 0.1)
            reached = t;
    }
    const motion::Vec3 end = m.joints.at(T - 1, 0);
    return {{"frames", T},
            {"seconds", (T - 1) / fps},
            {"mean_distance_m", sum / T},
            {"max_distance_m", worst},
            {"end_distance_m", std::hypot(end.x - pts.back().x, end.z - pts.back().z)},
            {"reaches_end_s", reached < 0 ? -1.0 : reached / fps},
            {"contact_foot_speed_mps", eval::contact_foot_speed(m.joints, m.contacts, fps)},
            {"root_turn_deg", travel_turn_deg(m.joints, fps)},
            {"body_turn_deg", body_turn_deg(m.joints)},
            {"path_turn_deg", path_turn_deg(pts)},
            {"tempo", m.path ? m.path->tempo : 0.0},
            {"passes", m.path ? m.path->passes : 0}};
}

// From above: the path in grey, the root's track in blue, a pose about every second.
void draw_from_above(const fs::path& file, const model::GeneratedMotion& m,
                     const std::vector<rig::FloorPoint>& pts, const std::string& title) {
    double lo_x = 1e9, hi_x = -1e9, lo_z = 1e9, hi_z = -1e9;
    for (const auto& p : pts)
        lo_x = std::min(lo_x, p.x), hi_x = std::max(hi_x, p.x), lo_z = std::min(lo_z, p.z),
        hi_z = std::max(hi_z, p.z);
    const double margin = 0.8, span = std::max(hi_x - lo_x, hi_z - lo_z) + 2 * margin;
    const int size = 640;
    const double s = (size - 40) / span;
    // Looking down: x to the right, z down the page (Y up, right-handed).
    auto px = [&](double x) { return 20 + (x - (lo_x + hi_x) / 2 + span / 2) * s; };
    auto py = [&](double z) { return 20 + (z - (lo_z + hi_z) / 2 + span / 2) * s; };
    io::CairoCanvas canvas(size, size + 30);
    cairo_t* cr = canvas.cr();
    cairo_translate(cr, 0, 30);
    cairo_set_source_rgb(cr, 0.75, 0.75, 0.75);
    cairo_set_line_width(cr, 6);
    for (size_t i = 0; i < pts.size(); ++i)
        (i ? cairo_line_to : cairo_move_to)(cr, px(pts[i].x), py(pts[i].z));
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.12, 0.47, 0.71);
    cairo_set_line_width(cr, 1.5);
    for (int t = 0; t < m.joints.n_frames; ++t)
        (t ? cairo_line_to : cairo_move_to)(cr, px(m.joints.at(t, 0).x), py(m.joints.at(t, 0).z));
    cairo_stroke(cr);
    const auto& parents = motion::t2m_skeleton().parents;
    const int every     = std::max(1, static_cast<int>(std::lround(m.fps)));
    for (int t = 0; t < m.joints.n_frames; t += every) {
        cairo_set_line_width(cr, 2);
        for (int j = 1; j < 22; ++j) {
            const io::LimbColour c =
                io::limb_colour(motion::t2m_skeleton().joint_names[static_cast<size_t>(j)]);
            cairo_set_source_rgb(cr, c.r, c.g, c.b);
            const motion::Vec3 a = m.joints.at(t, parents[j]), b = m.joints.at(t, j);
            cairo_move_to(cr, px(a.x), py(a.z));
            cairo_line_to(cr, px(b.x), py(b.z));
            cairo_stroke(cr);
        }
    }
    cairo_translate(cr, 0, -30);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, 14);
    cairo_move_to(cr, 10, 20);
    cairo_show_text(cr, title.c_str());
    canvas.write_png(file, "title");
}

// The pose of another take met at frame 50 of a 5 s walk.
json measure_keyframe(const model::TextToMotion& gen, uint64_t seed) {
    const model::GeneratedMotion arms =
        gen.generate(model::GenerateRequest::single("a person raises both arms", 60, seed + 1));
    model::GenerateRequest q           = model::GenerateRequest::single("a person walks forward", 100, seed);
    const model::GeneratedMotion plain = gen.generate(q);
    compose::KeyframeSpec key;
    key.frame = 50;
    for (int j = 0; j < 22; ++j)
        for (double v : {arms.joints.at(40, j).x, arms.joints.at(40, j).y, arms.joints.at(40, j).z})
            key.joints.push_back(v);
    q.keyframes                    = {key};
    const model::GeneratedMotion m = gen.generate(q);
    motion::JointPositions pose(1, 22);
    pose.xyz                            = key.joints;
    const motion::JointPositions placed = rig::place_key_pose(pose, m.joints, 50);
    double err = 0, worst = 0;
    for (int j = 0; j < 22; ++j) {
        const double e = motion::norm(m.joints.at(50, j) - placed.at(0, j));
        err += e / 22;
        worst = std::max(worst, e);
    }
    eval::JoinSet with(30), without(30);
    with.add(m.joints, 50);
    without.add(plain.joints, 50);
    auto peak = [](const eval::JoinSet& s) {
        double p = 0;
        for (double v : s.jerk_curves.front())
            if (std::isfinite(v)) p = std::max(p, v);
        return p;
    };
    auto area = [](const eval::JoinSet& s) {
        double a = 0;
        for (double v : s.jerk_curves.front())
            if (std::isfinite(v)) a += v;
        return a;
    };
    return {
        {"seed", seed},
        {"pose_error_mean_mm", 1000 * err},
        {"pose_error_max_mm", 1000 * worst},
        {"peak_jerk_with_key", peak(with)},
        {"peak_jerk_without", peak(without)},
        {"jerk_area_with_key", area(with)},
        {"jerk_area_without", area(without)},
        {"contact_foot_speed_with_key_mps", eval::contact_foot_speed(m.joints, m.contacts, m.fps)},
        // Where the take without the key had its feet down: how fast the key's window slides them.
        {"contact_foot_speed_with_key_on_plain_contacts_mps",
         eval::contact_foot_speed(m.joints, plain.contacts, m.fps)},
        {"contact_frames_with_key", std::count(m.contacts.begin(), m.contacts.end(), uint8_t(1))},
        {"contact_frames_without", std::count(plain.contacts.begin(), plain.contacts.end(), uint8_t(1))},
        {"contact_foot_speed_without_mps", eval::contact_foot_speed(plain.joints, plain.contacts, plain.fps)},
        {"bone_length_spread_mm", 1000 * eval::bone_length_spread(m.joints, motion::t2m_skeleton().parents)}};
}

// evaluate's transition table for key frames (eval/join_metrics.h): the jerk crop around frame 50 of
// `n` 5 s walks (seeds 1..n) with a key pose from frame 40 of a take of `key_text` (seed + 100), the
// same takes without the key, and
// the real joins of the dataset's clips; PJ and AUJ against the real jerk level.
json keyframe_joins(const model::TextToMotion& gen, const std::vector<motion::JointPositions>& clips,
                    const std::string& key_text, int n) {
    const eval::RealJoins real = eval::real_joins(clips, 30);
    eval::JoinSet with(30), without(30);
    for (int k = 1; k <= n; ++k) {
        const auto seed = static_cast<uint64_t>(k);
        const model::GeneratedMotion arms =
            gen.generate(model::GenerateRequest::single(key_text, 60, seed + 100));
        model::GenerateRequest q = model::GenerateRequest::single("a person walks forward", 100, seed);
        without.add(gen.generate(q).joints, 50);
        compose::KeyframeSpec key;
        key.frame = 50;
        key.joints.assign(arms.joints.xyz.begin() + 40 * 66, arms.joints.xyz.begin() + 41 * 66);
        q.keyframes = {key};
        with.add(gen.generate(q).joints, 50);
    }
    return {{"real", eval::summarize_joins(real.joins, real.jerk_level)},
            {"walk_with_key", eval::summarize_joins(with, real.jerk_level)},
            {"walk_without_key", eval::summarize_joins(without, real.jerk_level)}};
}

}  // namespace

int main(int argc, char** argv) {
    bool quick = false;
    fs::path figures, real_dir;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--quick") {
            quick = true;
        } else if (a == "--figures" && i + 1 < argc) {
            figures = argv[++i];
        } else if (a == "--real" && i + 1 < argc) {
            real_dir = argv[++i];
        } else {
            std::fprintf(
                a == "--help" ? stdout : stderr,
                "bench_control [--quick] [--figures DIR] [--real DATASET]: paths and keyframes on the "
                "bundled "
                "model, one JSON object\n  --quick    seed 1 only\n  --figures  also write pictures from "
                "above "
                "into DIR\n  --real     an imported dataset: the jerk around keys as evaluate's transition "
                "table measures joins, with its real row\n");
            return a == "--help" ? 0 : 2;
        }
    }
    const auto gen                    = model::TextToMotion::load(model::default_model_path());
    const std::vector<uint64_t> seeds = quick ? std::vector<uint64_t>{1} : std::vector<uint64_t>{1, 2, 3};
    const std::vector<std::pair<std::string, std::string>> prompts = {{"walk", "a person walks forward"},
                                                                      {"run", "a person runs"}};
    json out = {{"model", gen.info().name}, {"paths", json::array()}, {"keyframes", json::array()}};
    for (const NamedPath& path : test_paths()) {
        const auto pts = floor_points(path);
        for (const auto& [kind, text] : prompts) {
            for (uint64_t seed : seeds) {
                model::GenerateRequest q = model::GenerateRequest::single(text, 196, seed);
                q.path                   = compose::PathSpec{path.points, {}};
                model::GeneratedMotion m;
                const double ms = bench::time_it([&] { m = gen.generate(q); }, 1, false).median_ms;
                // The same prompt and seed straight ahead for as long: its contact-foot speed.
                const model::GeneratedMotion straight =
                    gen.generate(model::GenerateRequest::single(text, m.joints.n_frames, seed));
                // With times: the path at 1.0 m/s walking, 2.5 m/s running, evenly spread.
                const double speed = kind == "walk" ? 1.0 : 2.5, L = polyline_length(pts);
                model::GenerateRequest timed = q;
                double along                 = 0;
                timed.path->times            = {0};
                for (size_t i = 1; i < pts.size(); ++i) {
                    along += std::hypot(pts[i].x - pts[i - 1].x, pts[i].z - pts[i - 1].z);
                    timed.path->times.push_back(along / speed);
                }
                const model::GeneratedMotion t = gen.generate(timed);
                json row                       = {{"path", path.name},
                                                  {"prompt", text},
                                                  {"seed", seed},
                                                  {"path_length_m", L},
                                                  {"generate_ms", ms},
                                                  {"own_speed", measure_path(m, pts, m.fps)},
                                                  {"straight_contact_foot_speed_mps",
                                                   eval::contact_foot_speed(straight.joints, straight.contacts, m.fps)},
                                                  {"timed", measure_path(t, pts, t.fps)},
                                                  {"timed_requested_s", timed.path->times.back()}};
                out["paths"].push_back(row);
                std::fprintf(stderr, "%s %s seed %llu: mean %.3f m\n", path.name.c_str(), kind.c_str(),
                             static_cast<unsigned long long>(seed),
                             row["own_speed"]["mean_distance_m"].get<double>());
                if (!figures.empty() && seed == seeds.front())
                    draw_from_above(figures / ("control_" + path.name + "_" + kind + ".png"), m, pts,
                                    "\"" + text + "\" along the " + path.name + ", seed " +
                                        std::to_string(seed) + ", a pose a second (from above)");
            }
        }
    }
    for (uint64_t seed : seeds) out["keyframes"].push_back(measure_keyframe(gen, seed));
    if (!real_dir.empty()) {
        std::vector<motion::JointPositions> clips;
        for (const auto& entry : fs::directory_iterator(real_dir / "new_joints"))
            if (entry.path().extension() == ".npy") clips.push_back(io::read_joints_npy(entry.path(), 22));
        const int n           = quick ? 4 : 20;
        out["keyframe_joins"] = {
            {"a pose of another walk", keyframe_joins(gen, clips, "a person walks forward", n)},
            {"arms raised", keyframe_joins(gen, clips, "a person raises both arms", n)}};
    }
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
}
