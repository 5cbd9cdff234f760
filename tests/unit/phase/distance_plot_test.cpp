#include "io/distance_plot.h"

#include <cairo.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <functional>
#include <limits>
#include <numbers>

#include "core/error.h"
#include "phase/segments.h"
#include "support/temp_dir.h"

namespace phasefusion::io {
namespace {

// A 40-frame clip whose embedding goes round a circle twice: a distance matrix with structure.
struct Clip {
    int n_frames = 40;
    std::vector<double> distances;
};

Clip circle_clip() {
    Clip clip;
    std::vector<double> d;
    for (int i = 0; i < clip.n_frames; ++i) {
        d.push_back(std::cos(2 * std::numbers::pi * i / 20));
        d.push_back(std::sin(2 * std::numbers::pi * i / 20));
    }
    clip.distances = phase::distance_matrix(d, clip.n_frames, 2);
    return clip;
}

Rgb pixel_at(cairo_surface_t* png, int x, int y) {
    const unsigned char* data = cairo_image_surface_get_data(png);
    const int stride          = cairo_image_surface_get_stride(png);
    const std::uint32_t p =
        reinterpret_cast<const std::uint32_t*>(data + static_cast<ptrdiff_t>(y) * stride)[x];
    return {static_cast<std::uint8_t>(p >> 16), static_cast<std::uint8_t>(p >> 8),
            static_cast<std::uint8_t>(p)};
}

TEST(DistancePlot, WritesAPngWithTheScaleOnTheCells) {
    test::TempDir dir;
    const Clip clip                  = circle_clip();
    const std::filesystem::path path = dir / "distances.png";
    write_distance_plot(path, clip.distances, clip.n_frames, {{3, 23}, {10, 30}}, "circle twice");

    std::ifstream in(path, std::ios::binary);
    std::string head(8, '\0');
    in.read(head.data(), 8);
    EXPECT_EQ(head, std::string("\x89PNG\r\n\x1a\n", 8));
    EXPECT_EQ(test::count_entries(dir.path()), 1u);  // no temporary left behind

    cairo_surface_t* png = cairo_image_surface_create_from_png(path.c_str());
    ASSERT_EQ(cairo_surface_status(png), CAIRO_STATUS_SUCCESS);
    const DistancePlotLayout layout = distance_plot_layout(clip.n_frames);
    EXPECT_EQ(cairo_image_surface_get_width(png), layout.width);
    EXPECT_EQ(cairo_image_surface_get_height(png), layout.height);
    auto cell_centre = [&](int row, int column) {
        return pixel_at(png, layout.heatmap_x + column * layout.cell + layout.cell / 2,
                        layout.heatmap_y + row * layout.cell + layout.cell / 2);
    };
    // The diagonal is 0, the scale's minimum; frames 10 apart are opposite on the circle, the maximum.
    EXPECT_EQ(cell_centre(0, 0), distance_colour(0.0));
    EXPECT_EQ(cell_centre(17, 17), distance_colour(0.0));
    EXPECT_EQ(cell_centre(0, 20), distance_colour(0.0)) << "one period apart is distance 0 too";
    EXPECT_EQ(cell_centre(0, 10), distance_colour(1.0));
    EXPECT_NE(cell_centre(0, 5), distance_colour(0.0));
    EXPECT_NE(cell_centre(0, 5), distance_colour(1.0));
    EXPECT_EQ(pixel_at(png, 1, 1), (Rgb{255, 255, 255}));  // margin
    cairo_surface_destroy(png);
}

TEST(DistancePlot, ColourScale) {
    EXPECT_EQ(distance_colour(0.0), (Rgb{68, 1, 84}));
    EXPECT_EQ(distance_colour(1.0), (Rgb{253, 231, 37}));
    EXPECT_EQ(distance_colour(-3.0), distance_colour(0.0));
    EXPECT_EQ(distance_colour(7.0), distance_colour(1.0));
    EXPECT_EQ(distance_colour(std::numeric_limits<double>::quiet_NaN()), distance_colour(0.0));
    EXPECT_EQ(distance_colour(0.5), (Rgb{33, 144, 141}));
    const Rgb mid = distance_colour(0.0625);  // halfway between the first two anchors
    EXPECT_EQ(mid, (Rgb{70, 23, 103}));
}

TEST(DistancePlot, LayoutScalesTheCells) {
    EXPECT_EQ(distance_plot_layout(40).cell, 16);
    EXPECT_EQ(distance_plot_layout(200).cell, 3);
    EXPECT_EQ(distance_plot_layout(2000).cell, 1);
    const DistancePlotLayout l = distance_plot_layout(200);
    EXPECT_GT(l.width, l.heatmap_x + 200 * l.cell);
    EXPECT_GT(l.height, l.heatmap_y + 200 * l.cell);
}

TEST(DistancePlot, BadInputsLeaveNothingBehind) {
    test::TempDir dir;
    const Clip clip = circle_clip();
    auto bad        = [&](const std::function<void()>& f) {
        try {
            f();
        } catch (const Error& e) {
            return e.kind() == ErrorKind::BadInput;
        }
        return false;
    };
    const auto path = dir / "x.png";
    EXPECT_TRUE(bad([&] { write_distance_plot(path, clip.distances, 39, {}, "t"); }));
    EXPECT_TRUE(bad([&] { write_distance_plot(path, clip.distances, clip.n_frames, {{3, 40}}, "t"); }));
    EXPECT_TRUE(bad([&] { write_distance_plot(path, clip.distances, clip.n_frames, {}, "\xff\xfe"); }));
    std::vector<double> with_nan = clip.distances;
    with_nan[5]                  = std::numeric_limits<double>::quiet_NaN();
    EXPECT_TRUE(bad([&] { write_distance_plot(path, with_nan, clip.n_frames, {}, "t"); }));
    EXPECT_TRUE(bad([&] { write_distance_plot(path, {}, 0, {}, "t"); }));
    EXPECT_EQ(test::count_entries(dir.path()), 0u);
    // A missing folder is the file system's refusal.
    try {
        write_distance_plot(dir / "no/such/dir.png", clip.distances, clip.n_frames, {}, "t");
        ADD_FAILURE() << "wrote into a missing folder";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Io);
    }
}

}  // namespace
}  // namespace phasefusion::io
