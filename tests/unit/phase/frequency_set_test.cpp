#include "phase/frequency_set.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "core/error.h"

namespace phasefusion::phase {
namespace {

TEST(FrequencySet, DivisorsOf30CycleOverThePhases) {
    FrequencySetConfig config;
    config.n_phases                 = 20;
    const std::vector<int> expected = {1, 2, 3, 5, 6, 10, 15, 30, 1, 2, 3, 5, 6, 10, 15, 30, 1, 2, 3, 5};
    EXPECT_EQ(make_frequency_set(config), expected);
}

TEST(FrequencySet, DefaultConfigMeetsThePaperRequirements) {
    const std::vector<int> freqs = make_frequency_set(FrequencySetConfig{});
    ASSERT_EQ(freqs.size(), 128u);
    EXPECT_EQ(*std::min_element(freqs.begin(), freqs.end()), 1);
    const int max_f = *std::max_element(freqs.begin(), freqs.end());
    EXPECT_EQ(max_f, 30);
    for (int f : freqs) EXPECT_EQ(max_f % f, 0) << f << " does not divide " << max_f;
    EXPECT_EQ(std::count(freqs.begin(), freqs.end(), 30), 16);
}

TEST(FrequencySet, PowerOfTwo) {
    FrequencySetConfig config;
    config.n_phases      = 6;
    config.max_frequency = 8;
    EXPECT_EQ(make_frequency_set(config), (std::vector<int>{1, 2, 4, 8, 1, 2}));
}

TEST(FrequencySet, ExactlyAsManyPhasesAsDivisors) {
    FrequencySetConfig config;
    config.n_phases      = 1;
    config.max_frequency = 1;
    EXPECT_EQ(make_frequency_set(config), std::vector<int>{1});
    config.n_phases      = 6;
    config.max_frequency = 12;
    EXPECT_EQ(make_frequency_set(config), (std::vector<int>{1, 2, 3, 4, 6, 12}));
}

TEST(FrequencySet, Divisors) {
    EXPECT_EQ(positive_divisors(1), std::vector<int>{1});
    EXPECT_EQ(positive_divisors(36), (std::vector<int>{1, 2, 3, 4, 6, 9, 12, 18, 36}));
    EXPECT_EQ(positive_divisors(13), (std::vector<int>{1, 13}));
}

std::string field_of_error(const FrequencySetConfig& config) {
    try {
        config.validate();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadInput);
        return e.where().field;
    }
    return "(no error)";
}

TEST(FrequencySet, ValidateNamesTheField) {
    FrequencySetConfig config;
    config.n_phases = 7;  // 30 has 8 divisors
    EXPECT_EQ(field_of_error(config), "n_phases");
    config.n_phases = 0;
    EXPECT_EQ(field_of_error(config), "n_phases");
    config               = FrequencySetConfig{};
    config.max_frequency = 0;
    EXPECT_EQ(field_of_error(config), "max_frequency");
    config.max_frequency = -30;
    EXPECT_EQ(field_of_error(config), "max_frequency");
    EXPECT_EQ(field_of_error(FrequencySetConfig{}), "(no error)");
    config.max_frequency = 0;
    EXPECT_THROW(make_frequency_set(config), Error);
}

}  // namespace
}  // namespace phasefusion::phase
