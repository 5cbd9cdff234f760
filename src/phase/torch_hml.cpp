#include "phase/torch_hml.h"

namespace phasefusion::phase {

using torch::indexing::None;
using torch::indexing::Slice;

torch::Tensor recover_from_ric_torch(const torch::Tensor& f, const motion::HmlLayout& layout) {
    const int64_t B = f.size(0), T = f.size(1), J = layout.n_joints;
    auto rot_vel = f.index({Slice(), Slice(), layout.root_rot_velocity.begin});  // [B, T]
    // angle[t] = sum_{k < t} rot_vel[k]
    auto angle = torch::cat({torch::zeros({B, 1}, f.options()), rot_vel.index({Slice(), Slice(None, -1)})}, 1)
                     .cumsum(1);
    auto c = torch::cos(angle),
         s = torch::sin(angle);  // q = (c, 0, s, 0); qrot(conj(q), v) rotates by -2 angle
    // Rotation of (x, 0, z) by conj(q) = rotation about Y by -2 * angle:
    //   x' = cos(2a) x - sin(2a) z,  z' = sin(2a) x + cos(2a) z
    auto c2 = c * c - s * s, s2 = 2 * c * s;
    auto vel = f.index(
        {Slice(), Slice(), Slice(layout.root_linear_velocity.begin, layout.root_linear_velocity.end())});
    auto vx = vel.index({Slice(), Slice(), 0}), vz = vel.index({Slice(), Slice(), 1});
    // root[t].xz = sum_{k=1..t} R(q[k]) vel[k-1]
    auto vx_prev = torch::cat({torch::zeros({B, 1}, f.options()), vx.index({Slice(), Slice(None, -1)})}, 1);
    auto vz_prev = torch::cat({torch::zeros({B, 1}, f.options()), vz.index({Slice(), Slice(None, -1)})}, 1);
    auto root_x  = (c2 * vx_prev - s2 * vz_prev).cumsum(1);
    auto root_z  = (s2 * vx_prev + c2 * vz_prev).cumsum(1);
    auto root_y  = f.index({Slice(), Slice(), layout.root_y.begin});
    auto ric =
        f.index({Slice(), Slice(), Slice(layout.ric.begin, layout.ric.end())}).reshape({B, T, J - 1, 3});
    auto rx = ric.index({"...", 0}), ry = ric.index({"...", 1}), rz = ric.index({"...", 2});
    auto c2j = c2.unsqueeze(-1), s2j = s2.unsqueeze(-1);
    auto px     = c2j * rx - s2j * rz + root_x.unsqueeze(-1);
    auto pz     = s2j * rx + c2j * rz + root_z.unsqueeze(-1);
    auto joints = torch::stack({px, ry, pz}, -1);                           // [B, T, J-1, 3]
    auto root   = torch::stack({root_x, root_y, root_z}, -1).unsqueeze(2);  // [B, T, 1, 3]
    return torch::cat({root, joints}, 2);
}

torch::Tensor root_relative_joints(const torch::Tensor& f, const motion::HmlLayout& layout) {
    const int64_t B = f.size(0), T = f.size(1), J = layout.n_joints;
    auto ric =
        f.index({Slice(), Slice(), Slice(layout.ric.begin, layout.ric.end())}).reshape({B, T, J - 1, 3});
    auto y   = f.index({Slice(), Slice(), layout.root_y.begin}).reshape({B, T, 1});
    auto off = torch::stack({torch::zeros_like(y), y, torch::zeros_like(y)}, -1);  // [B, T, 1, 3]
    return torch::cat({torch::zeros({B, T, 1, 3}, f.options()), ric - off}, 2);
}

torch::Tensor mpjpe_per_frame(const torch::Tensor& a, const torch::Tensor& b, const motion::HmlLayout& layout,
                              JointFrame frame) {
    auto joints = frame == JointFrame::Global ? recover_from_ric_torch : root_relative_joints;
    return (joints(a, layout) - joints(b, layout)).norm(2, -1).mean(-1);
}

}  // namespace phasefusion::phase
