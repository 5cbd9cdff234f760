#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace phasefusion::io {

// A frame-distance matrix drawn as a PNG heatmap (supplement 1's "Euclidean loss matrices"), with
// chosen (t_s, t_e) pairs circled. Frame i is row i (top to bottom) and column i (left to right),
// so a pair sits above the diagonal at row t_s, column t_e. Colours follow a viridis-like scale
// from the matrix's minimum (dark purple) to its maximum (yellow); a colour bar shows the values.
// Needs cairo (libcairo2-dev). Calls share no state: separate calls may run on separate threads.

struct FramePair {
    int ts = 0;
    int te = 0;
};

struct Rgb {
    std::uint8_t r = 0, g = 0, b = 0;
    bool operator==(const Rgb&) const = default;
};

// The heatmap colour of a value at `fraction` of the way from the scale's minimum (0) to its
// maximum (1); clamped to [0, 1], NaN gives the minimum's colour.
Rgb distance_colour(double fraction);

// Where the heatmap lies in the image, in pixels: frame i covers columns [heatmap_x + i * cell,
// heatmap_x + (i + 1) * cell) and the same rows from heatmap_y. cell shrinks from 16 to 1 pixels as
// n_frames grows so the heatmap stays about 640 pixels wide.
struct DistancePlotLayout {
    int cell      = 1;
    int heatmap_x = 0, heatmap_y = 0;
    int width = 0, height = 0;  // the whole image
};
DistancePlotLayout distance_plot_layout(int n_frames);

// Writes the plot of `distances` [n_frames, n_frames] (row-major) atomically: the PNG is encoded
// in memory and then written through core/atomic_file, so `path` holds either its old content or
// the whole new image. Axes are labelled "frame"; `title` (UTF-8) goes on top; marks are circled
// and numbered 1, 2, ... in order (pass the pool best first). BadInput for n_frames outside
// [1, 4096], a wrong size, non-finite values, a mark outside the clip or a title that is not
// UTF-8; Io if the file cannot be written.
void write_distance_plot(const std::filesystem::path& path, const std::vector<double>& distances,
                         int n_frames, const std::vector<FramePair>& marks, const std::string& title);

}  // namespace phasefusion::io
