#include "data/splits.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <numeric>

namespace phasefusion::data {
namespace {

// FNV-1a: stable across platforms and library versions, unlike std::hash.
uint64_t fnv1a(const std::string& s) {
    uint64_t h = 1469598103934665603ull;
    for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
    return h;
}

}  // namespace

const char* split_name(Split split) {
    switch (split) {
        case Split::Train:
            return "train";
        case Split::Val:
            return "val";
        case Split::Test:
            return "test";
    }
    return "?";
}

std::vector<Split> assign_splits(const std::vector<TakeKey>& takes, const SplitConfig& config) {
    std::vector<Split> out(takes.size(), Split::Train);
    std::map<std::string, std::vector<size_t>> groups;
    for (size_t i = 0; i < takes.size(); ++i) groups[takes[i].group].push_back(i);
    for (auto& [_, members] : groups) {
        std::sort(members.begin(), members.end(),
                  [&](size_t a, size_t b) { return takes[a].order_key < takes[b].order_key; });
        const long n = static_cast<long>(members.size());
        if (n >= 3) {
            long n_test = std::max(1L, std::lround(static_cast<double>(n) * config.test_fraction));
            long n_val  = std::lround(static_cast<double>(n) * config.val_fraction);
            n_test      = std::min(n_test, n - 1);
            n_val       = std::min(n_val, n - 1 - n_test);
            for (long k = 0; k < n; ++k)
                out[members[k]] = k >= n - n_test           ? Split::Test
                                  : k >= n - n_test - n_val ? Split::Val
                                                            : Split::Train;
        } else {
            for (size_t m : members) {
                double u =
                    static_cast<double>(fnv1a(takes[m].order_key) >> 11) / static_cast<double>(1ull << 53);
                out[m] = u < config.test_fraction                         ? Split::Test
                         : u < config.test_fraction + config.val_fraction ? Split::Val
                                                                          : Split::Train;
            }
        }
    }
    return out;
}

}  // namespace phasefusion::data
