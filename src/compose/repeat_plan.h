#pragma once

#include <vector>

namespace phasefusion::compose {

// Decoding a periodic stretch once (paper 3.4, phase repetition: a motion of any length from one
// cycle). Where a segment plays whole cycles of a period of P model frames, its phase signal
// repeats every P lattice rows, and so does the decoder's output wherever the decoder's receptive
// field (`radius` rows each side: a stack of convolutions, replicate-padded only at the sequence's
// ends) lies inside the stretch. Such rows are copied from the first cycle instead of decoded: a
// 98 s walk decodes about as many rows as a 10 s one.
struct RepeatRun {
    int begin = 0, end = 0;  // lattice rows [begin, end) where row m's signal equals row m - period's
    int period = 0;          // whole model frames (rows), >= 1
};

struct RepeatPlan {
    // The lattice rows to decode, ascending: decoded together as one sequence (the rows on either
    // side of a cut meet as neighbours, which only the rows within `radius` of the cut see, and
    // those take a copy instead).
    std::vector<int> decoded;
    // [n_rows]: for lattice row m, the index in `decoded` of the row whose output m takes.
    std::vector<int> source;
};

// Runs must not overlap. A run is cut only where that leaves out at least one period of rows; the
// others decode every row (decoded = 0..n_rows-1, source[m] = m).
RepeatPlan plan_repeats(int n_rows, const std::vector<RepeatRun>& runs, int radius);

}  // namespace phasefusion::compose
