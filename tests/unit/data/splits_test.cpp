#include "data/splits.h"

#include <gtest/gtest.h>

#include <map>

namespace phasefusion::data {
namespace {

TEST(Splits, SevenTakesPerCellGiveFourOneTwoWithTheLastTakesInTest) {
    std::vector<TakeKey> takes;
    for (const char* cell : {"walk\tnormal", "run\tangry"})
        for (int k = 7; k >= 1; --k) takes.push_back({cell, std::string("00") + std::to_string(k)});
    auto s = assign_splits(takes, {});
    std::map<std::string, std::map<Split, int>> count;
    for (size_t i = 0; i < takes.size(); ++i) count[takes[i].group][s[i]]++;
    for (auto& [cell, c] : count) {
        EXPECT_EQ(c[Split::Train], 4) << cell;
        EXPECT_EQ(c[Split::Val], 1) << cell;
        EXPECT_EQ(c[Split::Test], 2) << cell;
    }
    // Take 007 and 006 are the last two: test. Take 005: val.
    EXPECT_EQ(s[0], Split::Test);
    EXPECT_EQ(s[1], Split::Test);
    EXPECT_EQ(s[2], Split::Val);
    EXPECT_EQ(s[6], Split::Train);
}

TEST(Splits, DeterministicAndIndependentOfOtherGroups) {
    std::vector<TakeKey> a = {{"x", "001"}, {"y", "solo-1"}, {"z", "solo-2"}};
    std::vector<TakeKey> b = a;
    b.push_back({"w", "other"});
    auto sa = assign_splits(a, {});
    auto sb = assign_splits(b, {});
    for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(sa[i], sb[i]);
    EXPECT_EQ(assign_splits(a, {}), sa);
}

}  // namespace
}  // namespace phasefusion::data
