#include "io/distance_plot.h"

#include <cairo.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numbers>

#include "core/atomic_file.h"
#include "core/error.h"
#include "io/cairo_canvas.h"

namespace phasefusion::io {

namespace {

constexpr int kMaxPlotFrames = 4096;  // a 4096-pixel square at 1 pixel per frame
constexpr int kMarginLeft = 70, kMarginTop = 50, kMarginRight = 120, kMarginBottom = 60;
constexpr int kTargetHeatmapPixels = 640;

// Matplotlib's viridis sampled at 9 points; linear in between.
constexpr std::array<Rgb, 9> kViridis = {{{68, 1, 84},
                                          {71, 44, 122},
                                          {59, 81, 139},
                                          {44, 113, 142},
                                          {33, 144, 141},
                                          {39, 173, 129},
                                          {92, 200, 99},
                                          {170, 220, 50},
                                          {253, 231, 37}}};

void set_rgb(cairo_t* cr, Rgb c) {
    cairo_set_source_rgb(cr, c.r / 255.0, c.g / 255.0, c.b / 255.0);
}

// 1, 2, 5, 10, 20, 50, ... frames between ticks, so there are at most about 10 of them.
int tick_step(int n_frames) {
    for (int step = 1;; step *= 10)
        for (int m : {1, 2, 5})
            if (n_frames / (step * m) <= 10) return step * m;
}

void show_text_centred(cairo_t* cr, const std::string& text, double x, double y) {
    cairo_text_extents_t ext;
    cairo_text_extents(cr, text.c_str(), &ext);
    cairo_move_to(cr, x - (ext.width / 2 + ext.x_bearing), y - (ext.height / 2 + ext.y_bearing));
    cairo_show_text(cr, text.c_str());
}

}  // namespace

Rgb distance_colour(double fraction) {
    if (!(fraction > 0)) return kViridis.front();
    if (fraction >= 1) return kViridis.back();
    const double at = fraction * (kViridis.size() - 1);
    const size_t i  = static_cast<size_t>(at);
    const double w  = at - static_cast<double>(i);
    auto mix        = [w](std::uint8_t a, std::uint8_t b) {
        return static_cast<std::uint8_t>(std::lround(a + w * (static_cast<double>(b) - a)));
    };
    const Rgb& a = kViridis[i];
    const Rgb& b = kViridis[i + 1];
    return {mix(a.r, b.r), mix(a.g, b.g), mix(a.b, b.b)};
}

DistancePlotLayout distance_plot_layout(int n_frames) {
    PF_EXPECT_INPUT(n_frames >= 1 && n_frames <= kMaxPlotFrames, (Where{"", 0, "n_frames"}),
                    "can plot 1 to {} frames, got {}", kMaxPlotFrames, n_frames);
    DistancePlotLayout layout;
    layout.cell      = std::clamp(kTargetHeatmapPixels / n_frames, 1, 16);
    layout.heatmap_x = kMarginLeft;
    layout.heatmap_y = kMarginTop;
    layout.width     = kMarginLeft + n_frames * layout.cell + kMarginRight;
    layout.height    = kMarginTop + n_frames * layout.cell + kMarginBottom;
    return layout;
}

void write_distance_plot(const std::filesystem::path& path, const std::vector<double>& distances,
                         int n_frames, const std::vector<FramePair>& marks, const std::string& title) {
    const DistancePlotLayout layout = distance_plot_layout(n_frames);
    const size_t n                  = static_cast<size_t>(n_frames);
    PF_EXPECT_INPUT(distances.size() == n * n, (Where{path.string(), 0, "distances"}),
                    "expected [{}, {}] = {} values, got {}", n, n, n * n, distances.size());
    for (size_t i = 0; i < distances.size(); ++i)
        PF_EXPECT_INPUT(std::isfinite(distances[i]),
                        (Where{path.string(), 0, fmt::format("distances[{}, {}]", i / n, i % n)}),
                        "not finite");
    for (size_t i = 0; i < marks.size(); ++i)
        PF_EXPECT_INPUT(
            marks[i].ts >= 0 && marks[i].ts < n_frames && marks[i].te >= 0 && marks[i].te < n_frames,
            (Where{path.string(), 0, fmt::format("marks[{}]", i)}), "({}, {}) is outside frames 0..{}",
            marks[i].ts, marks[i].te, n_frames - 1);

    const auto [lo_it, hi_it] = std::minmax_element(distances.begin(), distances.end());
    const double lo = *lo_it, hi = *hi_it;
    const double range = hi - lo;

    CairoCanvas canvas(layout.width, layout.height);
    cairo_t* cr = canvas.cr();

    // The heatmap goes straight into the pixels, so every cell has exactly its colour (no
    // antialiasing or filtering between cells).
    cairo_surface_flush(canvas.surface());
    unsigned char* data = cairo_image_surface_get_data(canvas.surface());
    const int stride    = cairo_image_surface_get_stride(canvas.surface());
    for (int i = 0; i < n_frames; ++i)
        for (int py = 0; py < layout.cell; ++py) {
            auto* row = reinterpret_cast<std::uint32_t*>(
                data + static_cast<ptrdiff_t>(layout.heatmap_y + i * layout.cell + py) * stride);
            for (int j = 0; j < n_frames; ++j) {
                const double v = distances[static_cast<size_t>(i) * n + j];
                const Rgb c    = distance_colour(range > 0 ? (v - lo) / range : 0.0);
                const std::uint32_t pixel =
                    (std::uint32_t{c.r} << 16) | (std::uint32_t{c.g} << 8) | std::uint32_t{c.b};
                std::fill_n(row + layout.heatmap_x + j * layout.cell, layout.cell, pixel);
            }
        }
    cairo_surface_mark_dirty(canvas.surface());

    const double map_size = static_cast<double>(n_frames) * layout.cell;
    const double x0 = layout.heatmap_x, y0 = layout.heatmap_y;
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);

    // Axes: a frame, ticks every `step` frames below and left of the heatmap, labels "frame".
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 1);
    cairo_rectangle(cr, x0 - 0.5, y0 - 0.5, map_size + 1, map_size + 1);
    cairo_stroke(cr);
    cairo_set_font_size(cr, 11);
    const int step = tick_step(n_frames);
    for (int f = 0; f < n_frames; f += step) {
        const double at = (f + 0.5) * layout.cell;
        cairo_move_to(cr, x0 + at, y0 + map_size);
        cairo_line_to(cr, x0 + at, y0 + map_size + 5);
        cairo_move_to(cr, x0 - 5, y0 + at);
        cairo_line_to(cr, x0, y0 + at);
        cairo_stroke(cr);
        show_text_centred(cr, std::to_string(f), x0 + at, y0 + map_size + 14);
        show_text_centred(cr, std::to_string(f), x0 - 22, y0 + at);
    }
    cairo_set_font_size(cr, 13);
    show_text_centred(cr, "frame", x0 + map_size / 2, y0 + map_size + 38);
    cairo_save(cr);
    cairo_translate(cr, x0 - 50, y0 + map_size / 2);
    cairo_rotate(cr, -std::numbers::pi / 2);
    show_text_centred(cr, "frame", 0, 0);
    cairo_restore(cr);
    cairo_set_font_size(cr, 15);
    show_text_centred(cr, title, x0 + map_size / 2, y0 / 2);

    // Colour bar: minimum at the bottom.
    const double bar_x = x0 + map_size + 20, bar_w = 16;
    const int bar_steps = std::max(2, static_cast<int>(map_size));
    for (int s = 0; s < bar_steps; ++s) {
        set_rgb(cr, distance_colour(1.0 - static_cast<double>(s) / (bar_steps - 1)));
        cairo_rectangle(cr, bar_x, y0 + map_size * s / bar_steps, bar_w, map_size / bar_steps + 0.5);
        cairo_fill(cr);
    }
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_font_size(cr, 11);
    cairo_move_to(cr, bar_x + bar_w + 4, y0 + 10);
    cairo_show_text(cr, fmt::format("{:.3g}", hi).c_str());
    cairo_move_to(cr, bar_x + bar_w + 4, y0 + map_size);
    cairo_show_text(cr, fmt::format("{:.3g}", lo).c_str());

    // Marks: circles around (row ts, column te), numbered in pool order.
    const double radius = std::max(5.0, 1.5 * layout.cell);
    for (size_t i = 0; i < marks.size(); ++i) {
        const double cx = x0 + (marks[i].te + 0.5) * layout.cell;
        const double cy = y0 + (marks[i].ts + 0.5) * layout.cell;
        cairo_new_sub_path(cr);
        cairo_arc(cr, cx, cy, radius, 0, 2 * std::numbers::pi);
        cairo_set_line_width(cr, 3.5);
        cairo_set_source_rgb(cr, 1, 1, 1);
        cairo_stroke_preserve(cr);
        cairo_set_line_width(cr, 1.5);
        cairo_set_source_rgb(cr, 0.85, 0.1, 0.1);
        cairo_stroke(cr);
        cairo_move_to(cr, cx + radius + 2, cy - radius);
        cairo_show_text(cr, std::to_string(i + 1).c_str());
    }

    canvas.write_png(path, "title");
}

}  // namespace phasefusion::io
