#include "motion/hml_layout.h"

#include <fmt/format.h>

#include "core/error.h"

namespace phasefusion::motion {

HmlLayout::HmlLayout(int joints) : n_joints(joints) {
    PF_CHECK(joints >= 2, "a skeleton needs at least 2 joints, got {}", joints);
    int at    = 0;
    auto next = [&](int size) {
        Slice s{at, size};
        at += size;
        return s;
    };
    root_rot_velocity    = next(1);
    root_linear_velocity = next(2);
    root_y               = next(1);
    ric                  = next((joints - 1) * 3);
    rot6d                = next((joints - 1) * 6);
    local_velocity       = next(joints * 3);
    foot_contact         = next(4);
    dim                  = at;
}

std::vector<std::pair<std::string, Slice>> HmlLayout::named_slices() const {
    return {{"root_rot_velocity", root_rot_velocity},
            {"root_linear_velocity", root_linear_velocity},
            {"root_y", root_y},
            {"ric", ric},
            {"rot6d", rot6d},
            {"local_velocity", local_velocity},
            {"foot_contact", foot_contact}};
}

std::string HmlLayout::describe_column(int column) const {
    for (const auto& [name, s] : named_slices())
        if (column >= s.begin && column < s.end()) return fmt::format("{}[{}]", name, column - s.begin);
    return fmt::format("column {} (outside the {}-d layout)", column, dim);
}

}  // namespace phasefusion::motion
