#pragma once

#include <vector>

namespace phasefusion::phase {

// The fixed integer frequencies F = {f_i} of the M phases (paper 3.2). min(F) is 1 so the
// non-repeatable part of a motion can be embedded, and max(F) is a common multiple of every f_i so
// that the signal of eq. 2 has period exactly 1 in k and repeats smoothly forever. Frequencies are
// in cycles per unit of k (one motion circle t_s..t_e), not in Hz.
struct FrequencySetConfig {
    int n_phases      = 128;  // M
    int max_frequency = 30;   // max(F); every positive divisor of it is used

    // BadInput naming the field: n_phases >= 1, max_frequency in [1, 1000000], and n_phases at
    // least the number of divisors of max_frequency (so every divisor, 1 and the maximum among
    // them, is present).
    void validate() const;
};

// The positive divisors of n in increasing order (n >= 1).
std::vector<int> positive_divisors(int n);

// [n_phases]: the divisors of max_frequency in increasing order, cycled until n_phases entries:
// for 30, 1 2 3 5 6 10 15 30 1 2 3 ...; for 8, 1 2 4 8 1 2 ... Validates the config.
std::vector<int> make_frequency_set(const FrequencySetConfig& config);

}  // namespace phasefusion::phase
