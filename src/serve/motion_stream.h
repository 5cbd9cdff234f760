#pragma once

#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "model/motion_continuation.h"
#include "model/text_to_motion.h"
#include "serve/api_request.h"
#include "serve/job_queue.h"

namespace phasefusion::serve {

// One endless stream (POST /v1/streams): segments of motion generated one after another on the
// job queue, each continuing from the last frame kept (model::continue_motion), at least
// kLowWaterSeconds ahead of the frames sent. A new prompt keeps the frames up to about
// kPromptLeadSeconds past the last one sent (the time to generate the next segment) and starts the
// next segment from the last of them. A segment that fails closes the stream with a reason; one
// that a close or a new prompt makes useless is cancelled between its denoiser steps.
// Thread-safe; jobs hold a shared_ptr to it.
class MotionStream : public std::enable_shared_from_this<MotionStream> {
  public:
    static constexpr double kLowWaterSeconds   = 3;
    static constexpr double kPromptLeadSeconds = 2;

    struct Frame {
        long index  = 0;
        int segment = 0;
        std::shared_ptr<const std::string> text;
        model::ContinuationPoint point;  // its joints and model-rate features
    };
    struct SentFrame {
        long index  = 0;
        int segment = 0;
        std::shared_ptr<const std::string> text;
        std::vector<double> joints;  // [J * 3] metres
    };
    struct Batch {
        std::vector<SentFrame> frames;
        bool closed = false;
        std::string reason;
    };
    struct PromptAccepted {
        int segment = 0;
        long start  = 0;
    };
    // Submits a job at priority; false if the queue refused it (stopping).
    using Scheduler = std::function<bool(JobQueue::Job)>;
    using OnSegment = std::function<void(double milliseconds, bool ok)>;

    MotionStream(std::string id, StreamCall call, Scheduler scheduler, OnSegment on_segment);
    void start();  // schedules the first segment

    const std::string& id() const { return id_; }
    double fps() const { return call_.fps; }

    // The reader (GET): one at a time.
    bool attach();
    void detach();
    // Frames from `from` on (at most `max`), waiting up to `timeout` for the first; or closed.
    Batch wait_frames(long from, size_t max, std::chrono::milliseconds timeout);
    // Frames [0, upto) have been sent.
    void mark_sent(long upto);

    // Unset when the stream has closed (its segment failed, it was deleted or timed out).
    std::optional<PromptAccepted> set_prompt(const StreamCall& prompt);
    void close(const std::string& reason);
    bool closed() const;
    // No reader and no request for at least `idle`.
    bool idle_for(std::chrono::steady_clock::duration idle) const;
    long frames_sent() const;

  private:
    // With mutex_ held.
    void maybe_schedule();
    void close_locked(const std::string& reason);
    // What the segment begun in `epoch` no longer needs to finish: the stream closed or re-prompted.
    bool superseded(long epoch) const;

    void run_segment(const GenerationWorker& worker, long epoch);
    void touch() { last_activity_ = std::chrono::steady_clock::now(); }

    const std::string id_;
    const StreamCall call_;
    Scheduler scheduler_;
    OnSegment on_segment_;
    mutable std::mutex mutex_;
    std::condition_variable changed_;
    std::deque<Frame> frames_;  // from the last sent frame on
    long end_ = 0, sent_ = 0;   // frames made, frames sent
    // What the next segment generates: its text and settings, its index and its seed.
    std::shared_ptr<const std::string> text_;
    double guidance_          = model::kDefaultGuidance;
    uint64_t seed_            = model::kDefaultSeed;  // of the current prompt's first segment
    int prompt_first_segment_ = 0, next_segment_ = 0;
    long epoch_     = 0;  // bumped by a prompt: a segment begun before it is dropped
    bool in_flight_ = false, reader_ = false, closed_ = false;
    std::string reason_;
    std::chrono::steady_clock::time_point last_activity_ = std::chrono::steady_clock::now();
};

}  // namespace phasefusion::serve
