#include "rig/two_bone_ik.h"

#include <algorithm>
#include <cmath>

namespace phasefusion::rig {
using motion::Vec3;

TwoBoneSolution solve_two_bone_ik(const Vec3& root, const Vec3& mid, const Vec3& end, const Vec3& target,
                                  const Vec3& bend, const TwoBoneOptions& o) {
    const double softness = o.softness;
    const double a = motion::norm(mid - root), b = motion::norm(end - mid);
    const Vec3 to_target = target - root;
    const double wanted  = motion::norm(to_target);
    if (!(a > 0) || !(b > 0)) return {mid, end, false};
    // The direction to the target; a target on the root keeps the old chain's direction.
    const Vec3 old_dir = end - root;
    const Vec3 dir     = wanted > 1e-12                  ? to_target * (1.0 / wanted)
                         : motion::norm(old_dir) > 1e-12 ? motion::normalize(old_dir)
                                                         : motion::normalize(mid - root);
    const double lo = std::abs(a - b), hi = a + b;
    double d = std::clamp(wanted, lo, hi);
    if (softness > 0 && wanted > hi - softness)
        d = hi - softness * std::exp(-(wanted - (hi - softness)) / softness);
    // The plane: the old mid's offset across the root-target line (plus the hint's pull), else the
    // hint.
    const Vec3 bend_across = bend - dir * motion::dot(bend, dir);
    Vec3 across            = (mid - root) - dir * motion::dot(mid - root, dir);
    if (o.hinge && motion::norm(bend_across) > 1e-12) {
        const Vec3 h    = motion::normalize(bend_across);
        const double on = motion::dot(across, h);
        if (on < 0) across += h * (-2 * on);
    }
    if (o.bend_weight > 0 && motion::norm(bend_across) > 1e-12)
        across += motion::normalize(bend_across) * o.bend_weight;
    if (motion::norm(across) < 1e-9 * a) across = bend_across;
    if (motion::norm(across) < 1e-12) {
        // Neither gives a plane: any direction across the line.
        const Vec3 axis = std::abs(dir.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
        across          = motion::cross(dir, axis);
    }
    across = motion::normalize(across);
    // Law of cosines for the angle at the root.
    const double cos_root = d > 0 ? std::clamp((a * a + d * d - b * b) / (2 * a * d), -1.0, 1.0) : 1.0;
    const double sin_root = std::sqrt(std::max(0.0, 1 - cos_root * cos_root));
    TwoBoneSolution s;
    s.mid     = root + dir * (a * cos_root) + across * (a * sin_root);
    s.end     = root + dir * d;
    s.reached = wanted >= lo - 1e-9 && wanted <= hi + 1e-9;
    return s;
}

}  // namespace phasefusion::rig
