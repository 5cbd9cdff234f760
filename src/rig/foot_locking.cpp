#include "rig/foot_locking.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/error.h"
#include "motion/hml_skeleton.h"
#include "rig/two_bone_ik.h"

namespace phasefusion::rig {
namespace {
using motion::JointPositions;
using motion::Vec3;

// SMPL-22 joints of one leg, and its two contact channels.
struct Leg {
    int hip, knee, ankle, toe;
    int ankle_channel, toe_channel;
};

// The legs from the skeleton's foot-contact joints (HumanML3D's fid_l, fid_r: ankle, toe) and
// their parents, in the contact channels' order.
Leg leg_of(const motion::HmlSkeleton& sk, const std::array<int, 2>& foot, int ankle_channel,
           int toe_channel) {
    const int knee = sk.parents[foot[0]];
    return {sk.parents[knee], knee, foot[0], foot[1], ankle_channel, toe_channel};
}
const Leg kLegs[2] = {leg_of(motion::t2m_skeleton(), motion::t2m_skeleton().fid_l, kLeftAnkle, kLeftToe),
                      leg_of(motion::t2m_skeleton(), motion::t2m_skeleton().fid_r, kRightAnkle, kRightToe)};

// One joint of a foot pinned at one point over frames [first, end).
struct Pin {
    int first = 0, end = 0;
    bool toe = false;  // the toe is pinned, else the ankle
    Vec3 at;
};

int frames_of(double seconds, double fps) {
    return std::max(1, static_cast<int>(std::lround(seconds * fps)));
}

// Stage 1: the floor under each frame. Samples where a contact joint touches (its height over its
// real contact height), weighted by a Gaussian in time; frames far from every sample take the
// overall median. Twice: the second pass leaves out the samples more than `contact_tolerance` from
// the first pass's floor (a channel that rises while the heel is still in the air).
struct FloorSample {
    int t;
    double d;
};

std::vector<double> smooth_floor(const std::vector<FloorSample>& samples, int T, double sigma) {
    std::vector<double> floor(T, 0.0);
    if (samples.empty()) return floor;  // never touches: nothing says where the floor is
    std::vector<double> all;
    for (const auto& s : samples) all.push_back(s.d);
    std::nth_element(all.begin(), all.begin() + all.size() / 2, all.end());
    const double median = all[all.size() / 2];
    const int radius    = static_cast<int>(std::ceil(4 * sigma));
    std::vector<double> kernel(radius + 1);
    for (int k = 0; k <= radius; ++k) kernel[k] = std::exp(-0.5 * (k / sigma) * (k / sigma));
    std::vector<double> sum(T, 0.0), count(T, 0.0);
    for (const auto& s : samples) sum[s.t] += s.d, count[s.t] += 1;
    for (int t = 0; t < T; ++t) {
        double a = 0, w = 0;
        for (int u = std::max(0, t - radius); u <= std::min(T - 1, t + radius); ++u) {
            if (count[u] == 0) continue;
            const double k = kernel[std::abs(u - t)];
            a += k * sum[u], w += k * count[u];
        }
        floor[t] = w > 1e-6 ? a / w : median;
    }
    return floor;
}

std::vector<double> floor_heights(const JointPositions& P, const FootContacts& c, double fps,
                                  const FootLocking& o) {
    const int T = P.n_frames;
    std::vector<FloorSample> samples;
    for (int t = 0; t < T; ++t)
        for (const Leg& leg : kLegs) {
            if (c.at(t, leg.toe_channel)) samples.push_back({t, P.at(t, leg.toe).y - o.toe_contact_height});
            if (c.at(t, leg.ankle_channel))
                samples.push_back({t, P.at(t, leg.ankle).y - o.ankle_contact_height});
        }
    // Where the channels are silent for a while (a run whose channels never pass `on`), the strides'
    // footfalls stand in: the frames where the lower toe is lowest within a stride's reach.
    const int quiet = frames_of(o.silent_contacts_s, fps), reach = frames_of(o.footfall_s, fps);
    std::vector<int> last_sample(T, -1), next_sample(T, -1);
    for (const auto& s : samples) last_sample[s.t] = next_sample[s.t] = s.t;
    for (int t = 1; t < T; ++t)
        if (last_sample[t] < 0) last_sample[t] = last_sample[t - 1];
    for (int t = T - 2; t >= 0; --t)
        if (next_sample[t] < 0) next_sample[t] = next_sample[t + 1];
    auto lower_toe = [&](int t) { return std::min(P.at(t, kLegs[0].toe).y, P.at(t, kLegs[1].toe).y); };
    for (int t = 0; t < T; ++t) {
        const bool silent = (last_sample[t] < 0 || t - last_sample[t] > quiet) &&
                            (next_sample[t] < 0 || next_sample[t] - t > quiet);
        if (!silent) continue;
        bool lowest = true;
        for (int u = std::max(0, t - reach); lowest && u <= std::min(T - 1, t + reach); ++u)
            lowest = lower_toe(u) > lower_toe(t) || (lower_toe(u) == lower_toe(t) && u >= t);
        if (lowest) samples.push_back({t, lower_toe(t) - o.toe_contact_height});
    }
    const double sigma              = std::max(1.0, o.floor_sigma_s * fps);
    const std::vector<double> first = smooth_floor(samples, T, sigma);
    std::vector<FloorSample> kept;
    for (const auto& s : samples)
        if (std::abs(s.d - first[s.t]) <= o.contact_tolerance) kept.push_back(s);
    return kept.empty() ? first : smooth_floor(kept, T, sigma);
}

// Where the feet of `rigid` go: moved by the reference's offset from them, low-passed (a Gaussian
// of `reference_smoothing_s`). Other joints are rigid's.
JointPositions feet_following(const JointPositions& rigid, const JointPositions& reference, double fps,
                              const FootLocking& o) {
    const int T        = rigid.n_frames;
    const double sigma = std::max(1e-3, o.reference_smoothing_s * fps);
    const int radius   = static_cast<int>(std::ceil(3 * sigma));
    JointPositions out = rigid;
    for (const Leg& leg : kLegs)
        for (int j : {leg.ankle, leg.toe})
            for (int t = 0; t < T; ++t) {
                Vec3 sum;
                double w = 0;
                for (int u = std::max(0, t - radius); u <= std::min(T - 1, t + radius); ++u) {
                    const double k = std::exp(-0.5 * ((u - t) / sigma) * ((u - t) / sigma));
                    sum += (reference.at(u, j) - rigid.at(u, j)) * k;
                    w += k;
                }
                // An offset of more than a few centimetres is the recovered bones folding (a tucked
                // jump's shin 40 cm short): reaching for it folds the rigid knee, so it fades out.
                const Vec3 offset = sum * (1.0 / w);
                const double n    = motion::norm(offset);
                const double keep =
                    std::clamp((2 * o.max_reference_offset - n) / o.max_reference_offset, 0.0, 1.0);
                out.set(t, j, rigid.at(t, j) + offset * keep);
            }
    return out;
}

// Stage 1b: a channel that says "down" while its joint is well above where it touches the floor is
// not believed (the channel rises a frame or two before the heel lands): pinning it there would
// pull the swinging foot down early.
FootContacts plausible_contacts(const JointPositions& R, const FootContacts& c, const FootLocking& o) {
    FootContacts out = c;
    for (int t = 0; t < R.n_frames; ++t)
        for (const Leg& leg : kLegs) {
            if (c.at(t, leg.ankle_channel) &&
                R.at(t, leg.ankle).y > o.ankle_contact_height + o.contact_tolerance)
                out.set(t, leg.ankle_channel, false);
            if (c.at(t, leg.toe_channel) && R.at(t, leg.toe).y > o.toe_contact_height + o.contact_tolerance)
                out.set(t, leg.toe_channel, false);
        }
    return out;
}

// Stage 2: the pins of one foot, contact by contact. Each joint is pinned while its own channel
// says it touches. The first pin of a contact sits at the joint's mean position over its frames, at
// the real contact height; a pin that starts while the foot's other joint is pinned is placed one
// foot length from that pin, along the foot's heading at that frame, so that ankle and toe pinned
// together hold the foot flat and never pull it apart.
struct FootPins {
    std::vector<Pin> ankle, toe;
};

Vec3 horizontal_direction(const Vec3& v) {
    const double h = std::hypot(v.x, v.z);
    return h > 1e-12 ? Vec3{v.x / h, 0, v.z / h} : Vec3{0, 0, 1};
}

// A point at height `y` one foot length `len` from `from` (at its own height) along `heading`.
Vec3 foot_length_away(const Vec3& from, const Vec3& heading, double y, double len) {
    const double dy = y - from.y, across = std::sqrt(std::max(0.0, len * len - dy * dy));
    return {from.x + heading.x * across, y, from.z + heading.z * across};
}

FootPins plan_pins(const JointPositions& P, double len, const FootContacts& c, const Leg& leg,
                   const FootLocking& o) {
    FootPins pins;
    const int T              = P.n_frames;
    const int ch[2]          = {leg.ankle_channel, leg.toe_channel};
    const int joint[2]       = {leg.ankle, leg.toe};
    const double height[2]   = {o.ankle_contact_height, o.toe_contact_height};
    std::vector<Pin>* out[2] = {&pins.ankle, &pins.toe};
    int open[2]              = {-1, -1};        // index of the joint's pin in progress
    bool spent[2]            = {false, false};  // the channel's contact outran its pin
    Vec3 start[2];                              // where the reference joint was when its pin began
    auto travelled = [&](int k, int t) {
        const Vec3 d = P.at(t, joint[k]) - start[k];
        return std::hypot(d.x, d.z);
    };
    for (int t = 0; t <= T; ++t) {
        for (int k = 0; k < 2; ++k) {
            const bool on = t < T && c.at(t, ch[k]);
            if (!on) spent[k] = false;
            if (open[k] >= 0 && (!on || travelled(k, t) > o.max_pin_travel)) {
                (*out[k])[open[k]].end = t;
                open[k]                = -1;
                spent[k]               = on;
            }
        }
        if (t == T) break;
        for (int k = 0; k < 2; ++k) {
            if (!c.at(t, ch[k]) || open[k] >= 0 || spent[k]) continue;
            Pin pin;
            pin.first = pin.end = t;
            pin.toe             = k == 1;
            start[k]            = P.at(t, joint[k]);
            const int other     = 1 - k;
            if (open[other] >= 0) {
                const Vec3 from    = (*out[other])[open[other]].at;
                const Vec3 heading = horizontal_direction(P.at(t, joint[k]) - P.at(t, joint[other]));
                pin.at             = foot_length_away(from, heading * (k == 1 ? 1.0 : -1.0), height[k], len);
            } else {
                // The mean over the frames this pin will hold.
                Vec3 mean;
                int n = 0;
                for (int u = t; u < T && c.at(u, ch[k]) && (u == t || travelled(k, u) <= o.max_pin_travel);
                     ++u)
                    mean += P.at(u, joint[k]), ++n;
                mean   = mean * (1.0 / n);
                pin.at = {mean.x, height[k], mean.z};
            }
            out[k]->push_back(pin);
            open[k] = static_cast<int>(out[k]->size()) - 1;
        }
    }
    return pins;
}

// Stage 3: the foot's displacement per frame: onto its pins where one of its joints is pinned (the
// ankle's pin when both are), eased between pins. In the free stretches it moves from the one pin's
// displacement to the next one's by cubic Hermite curves that also take the displacement's rate of
// change at the pin (minus the joint's own velocity there), so the foot's velocity is continuous:
// it comes to rest on the pin and leaves it from rest. A long stretch eases out of one pin and into
// the next over `window` frames.
void ease_free_stretches(std::vector<Vec3>& D, const std::vector<uint8_t>& pinned, int window) {
    const int T     = static_cast<int>(D.size());
    auto slope_into = [&](int at, int from) {  // D[at] - D[from] where both are pinned; else 0
        const bool inside = at >= 0 && at < T && from >= 0 && from < T;
        return inside && pinned[at] && pinned[from] ? D[at] - D[from] : Vec3{};
    };
    auto hermite = [](const Vec3& p0, const Vec3& m0, const Vec3& p1, const Vec3& m1, double x, double L) {
        const double x2 = x * x, x3 = x2 * x;
        return p0 * (2 * x3 - 3 * x2 + 1) + m0 * ((x3 - 2 * x2 + x) * L) + p1 * (-2 * x3 + 3 * x2) +
               m1 * ((x3 - x2) * L);
    };
    for (int t = 0; t < T;) {
        if (pinned[t]) {
            ++t;
            continue;
        }
        int e = t;
        while (e < T && !pinned[e]) ++e;
        const bool before = t > 0, after = e < T;
        const Vec3 d0 = before ? D[t - 1] : Vec3{}, d1 = after ? D[e] : Vec3{};
        const Vec3 m0 = before ? slope_into(t - 1, t - 2) : Vec3{};  // per frame
        const Vec3 m1 = after ? slope_into(e + 1, e) : Vec3{};
        const int gap = e - t;
        for (int u = t; u < e; ++u) {
            if (before && after && gap <= 2 * window) {
                const double L = gap + 1;
                D[u]           = hermite(d0, m0, d1, m1, (u - t + 1) / L, L);
            } else {
                Vec3 d;
                const double L = window + 1;
                if (before && u - t + 1 < L) d += hermite(d0, m0, Vec3{}, Vec3{}, (u - t + 1) / L, L);
                if (after && e - u < L) d += hermite(Vec3{}, Vec3{}, d1, m1, 1 - (e - u) / L, L);
                D[u] = d;
            }
        }
        t = e;
    }
}

// v's direction; `fallback`'s where v is (nearly) zero, +Z where both are.
Vec3 unit_or(const Vec3& v, const Vec3& fallback) {
    if (motion::norm(v) > 1e-9) return motion::normalize(v);
    if (motion::norm(fallback) > 1e-9) return motion::normalize(fallback);
    return {0, 0, 1};
}

struct FootTargets {
    std::vector<Vec3> ankle, toe;  // [T]
};

std::vector<uint8_t> pinned_frames(const std::vector<Pin>& pins, int T) {
    std::vector<uint8_t> on(T, 0);
    for (const Pin& p : pins) std::fill(on.begin() + p.first, on.begin() + p.end, uint8_t(1));
    return on;
}

// One joint's displacement onto its own pins, eased between them. With lock_horizontal off,
// heights only.
std::vector<Vec3> joint_displacement(const JointPositions& P, const std::vector<Pin>& pins, int joint,
                                     int window, const FootLocking& o) {
    const int T = P.n_frames;
    std::vector<Vec3> D(T);
    std::vector<uint8_t> pinned(T, 0);
    for (const Pin& pin : pins)
        for (int t = pin.first; t < pin.end; ++t) {
            D[t] = pin.at - P.at(t, joint);
            if (!o.lock_horizontal) D[t].x = D[t].z = 0;
            pinned[t] = 1;
        }
    ease_free_stretches(D, pinned, window);
    return D;
}

// Where the ankle and toe go: each displaced onto its own pins (across the floor eased over the
// swing, in height over the short blend: a pinned foot sits lower than the model put it, and
// carrying that into the swing would drag the toe along the floor), the pair then one foot length
// apart (the pinned joint stays, the other turns about it), the ankle lifted above its floor and
// the toe pitched up to the floor.
FootTargets foot_targets(const JointPositions& P, double len, const FootPins& pins, const Leg& leg, int swing,
                         int blend, const FootLocking& o) {
    const int T       = P.n_frames;
    auto displacement = [&](const std::vector<Pin>& pins_of, int joint) {
        std::vector<Vec3> across   = joint_displacement(P, pins_of, joint, swing, o);
        const std::vector<Vec3> up = joint_displacement(P, pins_of, joint, blend, o);
        for (size_t t = 0; t < across.size(); ++t) across[t].y = up[t].y;
        return across;
    };
    const auto Da     = displacement(pins.ankle, leg.ankle);
    const auto Dt     = displacement(pins.toe, leg.toe);
    const auto toe_on = pinned_frames(pins.toe, T), ankle_on = pinned_frames(pins.ankle, T);
    FootTargets f{std::vector<Vec3>(T), std::vector<Vec3>(T)};
    for (int t = 0; t < T; ++t) {
        Vec3 ankle = P.at(t, leg.ankle) + Da[t], toe = P.at(t, leg.toe) + Dt[t];
        if (toe_on[t] && !ankle_on[t]) {
            ankle = toe +
                    unit_or(ankle - toe, P.at(t, leg.ankle) - P.at(t, leg.toe)) * len;  // heel rolls over toe
        } else {
            toe = ankle + unit_or(toe - ankle, P.at(t, leg.toe) - P.at(t, leg.ankle)) * len;
        }
        if (ankle.y < o.ankle_floor) {
            const double lift = o.ankle_floor - ankle.y;
            ankle.y += lift, toe.y += lift;
        }
        if (toe.y < o.toe_floor)
            toe = foot_length_away(ankle, horizontal_direction(toe - ankle), o.toe_floor, len);
        f.ankle[t] = ankle, f.toe[t] = toe;
    }
    return f;
}

// Stage 4a: how far the body must come down at each frame for every leg to reach its ankle target,
// then widened and smoothed over the blend window so that it eases in (never less than needed at
// the frame that needs it, up to the smoothing's spread).
std::vector<double> pelvis_drop(const JointPositions& P, const FootTargets (&targets)[2], int blend,
                                const FootLocking& o) {
    const int T = P.n_frames;
    std::vector<double> need(T, 0.0);
    for (int f = 0; f < 2; ++f) {
        const Leg& leg      = kLegs[f];
        const double length = motion::norm(P.at(0, leg.knee) - P.at(0, leg.hip)) +
                              motion::norm(P.at(0, leg.ankle) - P.at(0, leg.knee));
        const double reach = std::min(o.max_reach * length, length - o.ik_softness);
        for (int t = 0; t < T; ++t) {
            const Vec3 hip = P.at(t, leg.hip), a = targets[f].ankle[t];
            const double across = std::hypot(a.x - hip.x, a.z - hip.z);
            if (across >= reach) continue;  // no drop helps: the leg goes as far as it can
            const double down = hip.y - a.y, can = std::sqrt(reach * reach - across * across);
            if (down > can) need[t] = std::max(need[t], std::min(down - can, o.max_pelvis_drop));
        }
    }
    // Dilate by the window, then a triangular smoothing of the same width.
    std::vector<double> wide(T, 0.0), out(T, 0.0);
    for (int t = 0; t < T; ++t)
        for (int u = std::max(0, t - blend); u <= std::min(T - 1, t + blend); ++u)
            wide[t] = std::max(wide[t], need[u]);
    for (int t = 0; t < T; ++t) {
        double s = 0, w = 0;
        for (int u = std::max(0, t - blend); u <= std::min(T - 1, t + blend); ++u) {
            const double k = blend + 1 - std::abs(u - t);
            s += k * wide[u], w += k;
        }
        out[t] = s / w;
    }
    return out;
}

void shift_down(JointPositions& P, const std::vector<double>& dy) {
    for (int t = 0; t < P.n_frames; ++t)
        for (int j = 0; j < P.n_joints; ++j) {
            Vec3 p = P.at(t, j);
            p.y -= dy[t];
            P.set(t, j, p);
        }
}

}  // namespace

LockedFeet lock_feet(const JointPositions& rigid, const FootContacts& contacts, double fps,
                     const FootLocking& o, const JointPositions* reference) {
    PF_CHECK(rigid.n_joints == 22, "foot locking needs the 22-joint SMPL skeleton, got {} joints",
             rigid.n_joints);
    PF_CHECK(contacts.n_frames == rigid.n_frames, "contacts for {} frames, motion of {}", contacts.n_frames,
             rigid.n_frames);
    const int T = rigid.n_frames, blend = frames_of(o.blend_s, fps), swing = frames_of(o.swing_s, fps);
    LockedFeet out;
    out.joints        = rigid;
    JointPositions& P = out.joints;
    if (T == 0) return out;
    PF_CHECK(!reference || (reference->n_frames == T && reference->n_joints == 22),
             "a reference of {} frames for {}", reference ? reference->n_frames : 0, T);
    // The feet's paths: the rigid fit's moved by the slow part of where the reference puts them
    // (the rigid fit moves the feet by as much as its bones differ from the recovered ones, which
    // lowered a walk's swing by 1.5 cm; the fast part is bone-length noise, which a rigid leg
    // reaching for it turns into a trembling knee).
    JointPositions R = reference ? feet_following(rigid, *reference, fps, o) : rigid;
    out.floor        = floor_heights(R, contacts, fps, o);
    shift_down(P, out.floor);
    shift_down(R, out.floor);

    out.contacts = plausible_contacts(R, contacts, o);

    FootPins pins[2];
    FootTargets targets[2];
    for (int f = 0; f < 2; ++f) {
        const double len = motion::norm(P.at(0, kLegs[f].toe) - P.at(0, kLegs[f].ankle));
        pins[f]          = plan_pins(R, len, out.contacts, kLegs[f], o);
        targets[f]       = foot_targets(R, len, pins[f], kLegs[f], swing, blend, o);
    }
    // The targets stay where they are in the world while the body comes down: the pins are points
    // on the floor, and a swinging foot keeps its path (its knee bends more) instead of dragging.
    // The contacts are the pinned frames.
    for (int f = 0; f < 2; ++f)
        for (int t = 0; t < T; ++t) {
            out.contacts.set(t, kLegs[f].ankle_channel, false);
            out.contacts.set(t, kLegs[f].toe_channel, false);
        }
    for (int f = 0; f < 2; ++f) {
        for (const Pin& p : pins[f].ankle)
            for (int t = p.first; t < p.end; ++t) out.contacts.set(t, kLegs[f].ankle_channel, true);
        for (const Pin& p : pins[f].toe)
            for (int t = p.first; t < p.end; ++t) out.contacts.set(t, kLegs[f].toe_channel, true);
    }
    out.pelvis_drop = pelvis_drop(P, targets, blend, o);
    shift_down(P, out.pelvis_drop);

    for (int f = 0; f < 2; ++f) {
        const Leg& leg = kLegs[f];
        for (int t = 0; t < T; ++t) {
            const Vec3 hip = P.at(t, leg.hip), knee = P.at(t, leg.knee), ankle = P.at(t, leg.ankle);
            // Knees bend forwards: the pelvis's facing is the hint for a straight leg.
            const Vec3 across       = P.at(t, kLegs[0].hip) - P.at(t, kLegs[1].hip);
            const Vec3 ahead        = motion::cross(across, Vec3{0, 1, 0});
            const TwoBoneSolution s = solve_two_bone_ik(hip, knee, ankle, targets[f].ankle[t], ahead,
                                                        {o.ik_softness, o.knee_bend_weight, true});
            const Vec3 foot         = targets[f].toe[t] - targets[f].ankle[t];
            P.set(t, leg.knee, s.mid);
            P.set(t, leg.ankle, s.end);
            P.set(t, leg.toe, s.end + foot);
        }
    }
    return out;
}

}  // namespace phasefusion::rig
