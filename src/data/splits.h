#pragma once

#include <string>
#include <vector>

namespace phasefusion::data {

enum class Split { Train, Val, Test };
const char* split_name(Split split);

struct SplitConfig {
    double val_fraction  = 0.1;
    double test_fraction = 0.25;
};

// One source take: `group` is what makes takes alike (the labels apart from the take number, e.g.
// content + style), `order_key` orders takes within a group (take number, then path).
struct TakeKey {
    std::string group;
    std::string order_key;
};

// Deterministic splits that never separate the windows of one take (the caller assigns a take's
// split to all its windows). In a group of n >= 3 takes the last round(n * test) go to test and
// the round(n * val) before them to val (at least one test take, at least one train take); takes
// in smaller groups are assigned by a hash of their order key, so adding files elsewhere never
// moves them. With the defaults a cell of 7 takes gives 4 train, 1 val, 2 test.
std::vector<Split> assign_splits(const std::vector<TakeKey>& takes, const SplitConfig& config);

}  // namespace phasefusion::data
