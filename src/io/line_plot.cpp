#include "io/line_plot.h"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>

#include "core/atomic_file.h"
#include "core/error.h"
#include "io/cairo_canvas.h"

namespace phasefusion::io {

void write_line_plot(const std::filesystem::path& path, const std::vector<LineSeries>& series,
                     const std::string& title, const std::string& x_label, const std::string& y_label,
                     bool log_y, int width, int height) {
    PF_EXPECT_INPUT(width >= 200 && width <= 8000 && height >= 150 && height <= 8000,
                    (Where{path.string(), 0, "size"}), "plot size {}x{} out of range", width, height);
    auto usable = [&](double x, double y) {
        return std::isfinite(x) && std::isfinite(y) && (!log_y || y > 0);
    };
    double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo, y_lo = x_lo, y_hi = -x_lo;
    for (const auto& s : series) {
        PF_EXPECT_INPUT(s.x.size() == s.y.size(), (Where{path.string(), 0, s.name}), "x has {} points, y {}",
                        s.x.size(), s.y.size());
        for (size_t i = 0; i < s.x.size(); ++i) {
            if (!usable(s.x[i], s.y[i])) continue;
            const double y = log_y ? std::log10(s.y[i]) : s.y[i];
            x_lo = std::min(x_lo, s.x[i]), x_hi = std::max(x_hi, s.x[i]);
            y_lo = std::min(y_lo, y), y_hi = std::max(y_hi, y);
        }
    }
    PF_EXPECT_INPUT(std::isfinite(x_lo), (Where{path.string(), 0, ""}), "nothing to plot: no finite point");
    if (x_hi == x_lo) x_hi = x_lo + 1;
    if (y_hi == y_lo) y_hi = y_lo + 1;
    const double pad = 0.05 * (y_hi - y_lo);
    y_lo -= pad, y_hi += pad;

    CairoCanvas canvas(width, height);
    cairo_t* cr = canvas.cr();
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);

    const double left = 80, right = 20, top = 40, bottom = 55;
    const double pw = width - left - right, ph = height - top - bottom;
    auto px = [&](double x) { return left + (x - x_lo) / (x_hi - x_lo) * pw; };
    auto py = [&](double y) { return top + (1 - (y - y_lo) / (y_hi - y_lo)) * ph; };

    // Frame, ticks and tick labels.
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 1);
    cairo_rectangle(cr, left + 0.5, top + 0.5, pw, ph);
    cairo_stroke(cr);
    cairo_set_font_size(cr, 11);
    for (int i = 0; i <= 4; ++i) {
        const double xv = x_lo + (x_hi - x_lo) * i / 4, yv = y_lo + (y_hi - y_lo) * i / 4;
        cairo_move_to(cr, px(xv), top + ph);
        cairo_line_to(cr, px(xv), top + ph + 5);
        cairo_move_to(cr, left - 5, py(yv));
        cairo_line_to(cr, left, py(yv));
        cairo_stroke(cr);
        std::string xs = fmt::format("{:.4g}", xv), ys = fmt::format("{:.3g}", log_y ? std::pow(10, yv) : yv);
        cairo_text_extents_t e;
        cairo_text_extents(cr, xs.c_str(), &e);
        cairo_move_to(cr, px(xv) - e.width / 2, top + ph + 18);
        cairo_show_text(cr, xs.c_str());
        cairo_text_extents(cr, ys.c_str(), &e);
        cairo_move_to(cr, left - 8 - e.width, py(yv) + 4);
        cairo_show_text(cr, ys.c_str());
    }
    cairo_set_font_size(cr, 13);
    cairo_text_extents_t e;
    cairo_text_extents(cr, x_label.c_str(), &e);
    cairo_move_to(cr, left + pw / 2 - e.width / 2, height - 12);
    cairo_show_text(cr, x_label.c_str());
    cairo_save(cr);
    cairo_translate(cr, 22, top + ph / 2);
    cairo_rotate(cr, -std::numbers::pi / 2);
    cairo_text_extents(cr, y_label.c_str(), &e);
    cairo_move_to(cr, -e.width / 2, 0);
    cairo_show_text(cr, y_label.c_str());
    cairo_restore(cr);
    cairo_set_font_size(cr, 15);
    cairo_text_extents(cr, title.c_str(), &e);
    cairo_move_to(cr, left + pw / 2 - e.width / 2, 25);
    cairo_show_text(cr, title.c_str());

    // Curves, clipped to the plot area, then the legend.
    cairo_save(cr);
    cairo_rectangle(cr, left, top, pw, ph);
    cairo_clip(cr);
    cairo_set_line_width(cr, 2);
    for (const auto& s : series) {
        cairo_set_source_rgb(cr, s.colour.r / 255.0, s.colour.g / 255.0, s.colour.b / 255.0);
        bool pen = false;
        for (size_t i = 0; i < s.x.size(); ++i) {
            if (!usable(s.x[i], s.y[i])) {
                pen = false;
                continue;
            }
            const double X = px(s.x[i]), Y = py(log_y ? std::log10(s.y[i]) : s.y[i]);
            if (pen)
                cairo_line_to(cr, X, Y);
            else
                cairo_move_to(cr, X, Y);
            pen = true;
        }
        cairo_stroke(cr);
    }
    cairo_restore(cr);
    cairo_set_font_size(cr, 12);
    double ly = top + 18;
    for (const auto& s : series) {
        cairo_set_source_rgb(cr, s.colour.r / 255.0, s.colour.g / 255.0, s.colour.b / 255.0);
        cairo_set_line_width(cr, 3);
        cairo_move_to(cr, left + pw - 150, ly - 4);
        cairo_line_to(cr, left + pw - 125, ly - 4);
        cairo_stroke(cr);
        cairo_set_source_rgb(cr, 0, 0, 0);
        cairo_move_to(cr, left + pw - 118, ly);
        cairo_show_text(cr, s.name.c_str());
        ly += 18;
    }

    canvas.write_png(path, "labels");
}

}  // namespace phasefusion::io
