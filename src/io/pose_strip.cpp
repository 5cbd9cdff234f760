#include "io/pose_strip.h"

#include <cairo.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "io/cairo_canvas.h"

namespace phasefusion::io {

LimbColour limb_colour(const std::string& nm) {
    // t2m names its sides L_ / R_, KIT with a leading L or R before an upper-case letter.
    auto side = [&](char c) {
        return nm.size() > 1 && nm[0] == c && (nm[1] == '_' || (nm[1] >= 'A' && nm[1] <= 'Z'));
    };
    if (side('L')) return {0.15, 0.35, 0.85};
    if (side('R')) return {0.85, 0.2, 0.15};
    return {0.1, 0.1, 0.1};
}

void write_pose_strip(const std::filesystem::path& png, const motion::JointPositions& joints,
                      const motion::HmlSkeleton& sk, const PoseStripOptions& o) {
    PF_EXPECT_INPUT(joints.n_frames >= 1 && joints.n_joints == sk.n_joints(),
                    (Where{png.string(), 0, "joints"}), "need at least one frame of {} joints",
                    sk.n_joints());
    const int n = std::clamp(o.n_poses, 1, 64);
    const int J = joints.n_joints;
    auto raw    = [&](int t, int j, int c) { return joints.xyz[(static_cast<size_t>(t) * J + j) * 3 + c]; };
    // The view looks across the clip's overall travel (its initial facing, +z, when it stays put),
    // so walking reads left to right.
    double ux        = raw(joints.n_frames - 1, 0, 0) - raw(0, 0, 0),
           uz        = raw(joints.n_frames - 1, 0, 2) - raw(0, 0, 2);
    const double len = std::hypot(ux, uz);
    if (len < 0.2)
        ux = 0, uz = 1;
    else
        ux /= len, uz /= len;
    auto p = [&](int t, int j, int c) {
        return c == 0 ? raw(t, j, 0) * ux + raw(t, j, 2) * uz : raw(t, j, c);
    };
    std::vector<int> frames;
    for (int i = 0; i < n; ++i) frames.push_back(n == 1 ? 0 : i * (joints.n_frames - 1) / (n - 1));
    // Side view: each pose is placed at its frame's slot, offset by its own root x so that
    // travel shows as spacing; poses are drawn relative to their root to stay in their slot.
    double min_y = 1e9, max_y = -1e9, half_w = 0.3;
    for (int t : frames)
        for (int j = 0; j < J; ++j) {
            min_y  = std::min(min_y, p(t, j, 1));
            max_y  = std::max(max_y, p(t, j, 1));
            half_w = std::max(half_w, std::abs(p(t, j, 0) - p(t, 0, 0)));
        }
    min_y              = std::min(min_y, 0.0);
    const double H_m   = std::max(1.0, max_y - min_y) + 0.2;
    const int top      = o.caption.empty() ? 10 : 34;
    const double scale = (o.height_px - top - 10) / H_m;
    const int slot_px  = static_cast<int>(std::ceil((2 * half_w + 0.2) * scale));
    const int width    = std::max(200, n * slot_px + 20);
    CairoCanvas canvas(width, o.height_px);
    cairo_t* cr = canvas.cr();
    auto to_px  = [&](int slot, double x_rel, double y) {
        return std::pair<double, double>{10 + (slot + 0.5) * slot_px + x_rel * scale,
                                         top + (max_y + 0.1 - y) * scale};
    };
    // Ground line.
    cairo_set_source_rgb(cr, 0.8, 0.8, 0.8);
    cairo_set_line_width(cr, 1);
    auto [gx0, gy] = to_px(0, -1e3, 0.0);
    (void)gx0;
    cairo_move_to(cr, 0, gy);
    cairo_line_to(cr, width, gy);
    cairo_stroke(cr);
    cairo_set_line_width(cr, 3);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
    for (int i = 0; i < n; ++i) {
        const int t = frames[static_cast<size_t>(i)];
        for (int j = 1; j < J; ++j) {
            const int par      = sk.parents[static_cast<size_t>(j)];
            const LimbColour c = limb_colour(sk.joint_names[static_cast<size_t>(j)]);
            cairo_set_source_rgb(cr, c.r, c.g, c.b);
            auto [x0, y0] = to_px(i, p(t, par, 0) - p(t, 0, 0), p(t, par, 1));
            auto [x1, y1] = to_px(i, p(t, j, 0) - p(t, 0, 0), p(t, j, 1));
            cairo_move_to(cr, x0, y0);
            cairo_line_to(cr, x1, y1);
            cairo_stroke(cr);
        }
    }
    if (!o.caption.empty()) {
        cairo_set_source_rgb(cr, 0, 0, 0);
        cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
        cairo_set_font_size(cr, 16);
        cairo_move_to(cr, 10, 22);
        cairo_show_text(cr, o.caption.c_str());
    }
    canvas.write_png(png, "caption");
}

}  // namespace phasefusion::io
