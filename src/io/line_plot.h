#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "io/distance_plot.h"

namespace phasefusion::io {

// Curves against a shared x axis drawn as a PNG (training and validation loss against step).
// Axes span the data (y from its minimum to maximum, or their log10 when log_y), with 5 labelled
// ticks each, a legend at the top right, and the title on top. Needs cairo, like distance_plot.

struct LineSeries {
    std::string name;
    std::vector<double> x, y;  // same length; non-finite points (and y <= 0 when log_y) are skipped
    Rgb colour;
};

// Writes the plot atomically (in-memory PNG through core/atomic_file). BadInput when no series
// has a drawable point, x and y differ in length, or a label is not UTF-8; Io if not writable.
void write_line_plot(const std::filesystem::path& path, const std::vector<LineSeries>& series,
                     const std::string& title, const std::string& x_label, const std::string& y_label,
                     bool log_y = false, int width = 800, int height = 500);

}  // namespace phasefusion::io
