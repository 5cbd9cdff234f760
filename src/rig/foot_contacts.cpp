#include "rig/foot_contacts.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "motion/hml_layout.h"

namespace phasefusion::rig {
namespace {

int contact_column(const motion::FeatureFrames& f) {
    for (int joints : {22, 21}) {
        const motion::HmlLayout L(joints);
        if (L.dim == f.dim) return L.foot_contact.begin;
    }
    PF_FAIL_INPUT((Where{"", 0, "features"}), "{} columns: not HumanML3D features of 22 or 21 joints", f.dim);
}

// Runs of `value` shorter than `shortest` frames that have the other value on both sides become the
// other value (a run at either end of the clip is kept: it may go on outside it).
void drop_short_runs(std::vector<uint8_t>& x, uint8_t value, int shortest) {
    const int T = static_cast<int>(x.size());
    for (int t = 0; t < T;) {
        if (x[t] != value) {
            ++t;
            continue;
        }
        int e = t;
        while (e < T && x[e] == value) ++e;
        if (t > 0 && e < T && e - t < shortest) std::fill(x.begin() + t, x.begin() + e, uint8_t(1 - value));
        t = e;
    }
}

}  // namespace

FootContacts contacts_from_features(const motion::FeatureFrames& f) {
    const int c0 = contact_column(f);
    FootContacts out{f.n_frames, std::vector<uint8_t>(static_cast<size_t>(f.n_frames) * kContactChannels)};
    for (int t = 0; t < f.n_frames; ++t)
        for (int c = 0; c < kContactChannels; ++c) out.set(t, c, f.row(t)[c0 + c] > 0.5f);
    return out;
}

FootContacts clean_contacts(const motion::FeatureFrames& f, double fps, const ContactCleaning& o) {
    PF_CHECK(o.off <= o.on && fps > 0, "contact hysteresis off {} > on {} or fps {}", o.off, o.on, fps);
    const int c0 = contact_column(f), T = f.n_frames;
    const int gap = std::max(1, static_cast<int>(std::lround(o.shortest_gap_s * fps)));
    const int len = std::max(1, static_cast<int>(std::lround(o.shortest_contact_s * fps)));
    FootContacts out{T, std::vector<uint8_t>(static_cast<size_t>(T) * kContactChannels)};
    std::vector<uint8_t> x(T);
    for (int c = 0; c < kContactChannels; ++c) {
        bool down = T > 0 && f.row(0)[c0 + c] > 0.5f;
        for (int t = 0; t < T; ++t) {
            const double v = f.row(t)[c0 + c];
            down           = down ? v >= o.off : v > o.on;
            x[t]           = down ? 1 : 0;
        }
        drop_short_runs(x, 0, gap);
        drop_short_runs(x, 1, len);
        for (int t = 0; t < T; ++t) out.set(t, c, x[t] != 0);
    }
    return out;
}

}  // namespace phasefusion::rig
