#pragma once

#include <functional>
#include <vector>

#include "model/text_to_motion.h"
#include "rig/floor_path.h"
#include "rig/keyframe_warp.h"

namespace phasefusion::model {

// The control stage of generation (docs/control.md): a take laid along a path or to an arrival
// spot, and key poses met at their frames. Between the recovery and the clean-up (the path: the
// clean-up then pins the feet of the warped motion) and after it (the key poses, which it must not
// move).

// A take as the pipeline made it before the clean-up; `next_features` is a loop's next frame.
struct RawTake {
    GeneratedMotion motion;
    motion::FeatureFrames next_features;
};
using TakeRunner = std::function<RawTake(const GenerateRequest&)>;

// A path's take is at most this long (seconds): a path far longer than the motion's speed can
// walk in an hour is refused before it is generated.
inline constexpr double kMaxPathSeconds = 3600;
// Tempo changes at most this much (a fraction) to meet a path's times before its stride changes.
inline constexpr double kPathTempoRange = 0.2;
// Without times, a path is walked at the motion's own speed: the take's lengths are scaled until its
// own travel is within this fraction of the path's length (the rest scales the stride).
inline constexpr double kPathLengthTolerance = 0.03;

// A take along a path without times must travel at least this fast on average (m/s; real walks of
// the elderly make 0.7): slower motion cannot say how long the path takes, and the bound is what
// lets the server know a path request's cost before it runs.
inline constexpr double kMinPathSpeed = 0.3;

// Upper bounds on what take_along_path runs for `request`: output frames of its longest pass, and
// passes (pipeline runs). For the server's work budget (serve/work_budget.h).
int path_take_frames_bound(const GenerateRequest& request);
int path_passes_bound(const GenerateRequest& request);

// The points `request` asks the take to follow: its path's, or a curve to its arrival spot from
// `start` (where the take's root starts).
std::vector<rig::FloorPoint> control_path_points(const GenerateRequest& request,
                                                 const rig::FloorPoint& start);

// Runs `run` until the take's own travel fits the path (lengths scaled; with times, the tempo within
// kPathTempoRange), then lays the take's joints along the path. `run` gets the request without its
// path, arrival and key poses. Records what it did in the result's path_report.
RawTake take_along_path(const GenerateRequest& request, const TakeRunner& run);

// The key poses of `request` (its keyframes as [1, 22, 3] poses).
std::vector<rig::KeyPose> key_poses_of(const GenerateRequest& request);

// Key poses met on the take, after the clean-up when it ran (rigid, on the first key's bones, which
// clean_generated_motion gave the take), on the raw joints otherwise.
void meet_key_poses(GeneratedMotion& motion, const GenerateRequest& request);

}  // namespace phasefusion::model
