#include "motion/facing.h"

#include <cmath>
#include <cstddef>

namespace phasefusion::motion {

std::vector<double> facing_angles(const std::vector<double>& xyz, int T, int J) {
    // t2m: hips 2 (right) and 1 (left), shoulders 17 (right) and 16 (left).
    std::vector<double> out(static_cast<size_t>(T));
    auto at     = [&](int t, int j, int c) { return xyz[(static_cast<size_t>(t) * J + j) * 3 + c]; };
    double prev = 0, offset = 0;
    for (int t = 0; t < T; ++t) {
        const double ax = at(t, 2, 0) - at(t, 1, 0) + at(t, 17, 0) - at(t, 16, 0);
        const double az = at(t, 2, 2) - at(t, 1, 2) + at(t, 17, 2) - at(t, 16, 2);
        double a        = std::atan2(ax, az);
        if (t > 0) {
            while (a + offset - prev > M_PI) offset -= 2 * M_PI;
            while (a + offset - prev < -M_PI) offset += 2 * M_PI;
        }
        out[static_cast<size_t>(t)] = prev = a + offset;
    }
    return out;
}

}  // namespace phasefusion::motion
