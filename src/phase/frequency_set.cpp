#include "phase/frequency_set.h"

#include "core/error.h"

namespace phasefusion::phase {

namespace {
// Far above any useful frequency for 20 fps clips of a few seconds; keeps the divisor search and
// f * k in eq. 2 well inside int and double precision.
constexpr int kMaxFrequencyLimit = 1000000;
}  // namespace

std::vector<int> positive_divisors(int n) {
    PF_CHECK(n >= 1, "divisors of {} requested", n);
    std::vector<int> small, large;
    for (int d = 1; static_cast<long long>(d) * d <= n; ++d) {
        if (n % d != 0) continue;
        small.push_back(d);
        if (d != n / d) large.push_back(n / d);
    }
    small.insert(small.end(), large.rbegin(), large.rend());
    return small;
}

void FrequencySetConfig::validate() const {
    PF_EXPECT_INPUT(n_phases >= 1, (Where{"", 0, "n_phases"}), "must be >= 1, got {}", n_phases);
    PF_EXPECT_INPUT(max_frequency >= 1 && max_frequency <= kMaxFrequencyLimit,
                    (Where{"", 0, "max_frequency"}), "{} is out of range [1, {}]", max_frequency,
                    kMaxFrequencyLimit);
    const size_t n_divisors = positive_divisors(max_frequency).size();
    PF_EXPECT_INPUT(static_cast<size_t>(n_phases) >= n_divisors, (Where{"", 0, "n_phases"}),
                    "{} phases cannot hold the {} divisors of max_frequency {}; use n_phases >= {} or a "
                    "max_frequency with fewer divisors",
                    n_phases, n_divisors, max_frequency, n_divisors);
}

std::vector<int> make_frequency_set(const FrequencySetConfig& config) {
    config.validate();
    const std::vector<int> divisors = positive_divisors(config.max_frequency);
    std::vector<int> freqs(static_cast<size_t>(config.n_phases));  // [M]
    for (size_t i = 0; i < freqs.size(); ++i) freqs[i] = divisors[i % divisors.size()];
    return freqs;
}

}  // namespace phasefusion::phase
