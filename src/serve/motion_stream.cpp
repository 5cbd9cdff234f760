#include "serve/motion_stream.h"

#include <cmath>

#include "core/error.h"
#include "core/log.h"

namespace phasefusion::serve {

MotionStream::MotionStream(std::string id, StreamCall call, Scheduler scheduler, OnSegment on_segment)
    : id_(std::move(id)),
      call_(std::move(call)),
      scheduler_(std::move(scheduler)),
      on_segment_(std::move(on_segment)) {
    text_     = std::make_shared<const std::string>(call_.text);
    guidance_ = call_.guidance;
    seed_     = call_.seed;
}

void MotionStream::start() {
    std::lock_guard lock(mutex_);
    maybe_schedule();
}

bool MotionStream::attach() {
    std::lock_guard lock(mutex_);
    if (reader_ || closed_) return false;
    reader_ = true;
    touch();
    return true;
}

void MotionStream::detach() {
    std::lock_guard lock(mutex_);
    reader_ = false;
    touch();
}

MotionStream::Batch MotionStream::wait_frames(long from, size_t max, std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    changed_.wait_for(lock, timeout, [&] { return closed_ || end_ > from; });
    Batch b;
    b.closed = closed_;
    b.reason = reason_;
    if (closed_) return b;
    for (const Frame& f : frames_)
        if (f.index >= from && b.frames.size() < max)
            b.frames.push_back({f.index, f.segment, f.text, f.point.joints.xyz});
    return b;
}

void MotionStream::mark_sent(long upto) {
    std::lock_guard lock(mutex_);
    sent_ = std::max(sent_, upto);
    // Keep the last frame sent: a new prompt may continue from it.
    while (frames_.size() > 1 && frames_.front().index < sent_ - 1) frames_.pop_front();
    touch();
    maybe_schedule();
}

std::optional<MotionStream::PromptAccepted> MotionStream::set_prompt(const StreamCall& p) {
    std::lock_guard lock(mutex_);
    if (closed_) return std::nullopt;
    touch();
    const long lead = std::lround(kPromptLeadSeconds * call_.fps);
    const long cut  = std::min(end_, sent_ + lead);
    while (!frames_.empty() && frames_.back().index >= cut) frames_.pop_back();
    end_      = frames_.empty() ? std::min(end_, cut) : frames_.back().index + 1;
    text_     = std::make_shared<const std::string>(p.text);
    guidance_ = p.guidance;
    // Its own seed counts from its first segment; else the stream's seed + the segment's index.
    seed_                 = p.has_seed ? p.seed : call_.seed;
    prompt_first_segment_ = p.has_seed ? next_segment_ : 0;
    ++epoch_;
    PromptAccepted a{next_segment_, end_};
    maybe_schedule();
    return a;
}

void MotionStream::close(const std::string& reason) {
    std::lock_guard lock(mutex_);
    close_locked(reason);
}

void MotionStream::close_locked(const std::string& reason) {
    if (closed_) return;
    closed_ = true;
    reason_ = reason;
    changed_.notify_all();
}

bool MotionStream::superseded(long epoch) const {
    return closed_ || epoch != epoch_;
}

bool MotionStream::closed() const {
    std::lock_guard lock(mutex_);
    return closed_;
}

bool MotionStream::idle_for(std::chrono::steady_clock::duration idle) const {
    std::lock_guard lock(mutex_);
    return !reader_ && std::chrono::steady_clock::now() - last_activity_ >= idle;
}

long MotionStream::frames_sent() const {
    std::lock_guard lock(mutex_);
    return sent_;
}

void MotionStream::maybe_schedule() {
    if (in_flight_ || closed_) return;
    const long low = std::lround(kLowWaterSeconds * call_.fps);
    if (end_ - sent_ >= low) return;
    in_flight_        = true;
    const long epoch  = epoch_;
    auto self         = shared_from_this();
    const bool queued = scheduler_([self, epoch](const GenerationWorker& w) { self->run_segment(w, epoch); });
    if (!queued) in_flight_ = false;
}

void MotionStream::run_segment(const GenerationWorker& worker, long epoch) {
    std::optional<model::ContinuationPoint> from;
    model::PromptSegment seg;
    int segment = 0;
    std::shared_ptr<const std::string> text;
    {
        std::lock_guard lock(mutex_);
        if (superseded(epoch)) {
            in_flight_ = false;
            maybe_schedule();
            return;
        }
        if (!frames_.empty()) from = frames_.back().point;
        segment      = next_segment_;
        text         = text_;
        seg.text     = *text_;
        seg.n_frames = segment_frames(call_);
        seg.seed     = seed_ + static_cast<uint64_t>(segment - prompt_first_segment_);
        seg.guidance = guidance_;
    }
    model::GenerateRequest q;
    q.fps     = call_.fps;
    q.tempo   = call_.tempo;
    q.steps   = call_.steps;
    q.on_step = [this, epoch](int, int) {
        std::lock_guard lock(mutex_);
        if (superseded(epoch))
            throw Error(ErrorKind::Cancelled, {}, "the stream no longer needs this segment");
    };
    const auto t0 = std::chrono::steady_clock::now();
    model::GeneratedMotion m;
    bool ok = true, cancelled = false;
    try {
        if (from) {
            m = worker.continue_motion(*from, seg, q);
        } else {
            q.segments = {seg};
            m          = worker.generate(q);
        }
    } catch (const Error& e) {
        cancelled = e.kind() == ErrorKind::Cancelled;
        ok        = false;
        if (!cancelled) log::warn("serve", "stream {}: segment {} failed: {}", id_, segment, e.what());
    } catch (const std::exception& e) {
        log::warn("serve", "stream {}: segment {} failed: {}", id_, segment, e.what());
        ok = false;
    }
    if (on_segment_ && !cancelled)
        on_segment_(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count(),
                    ok);
    std::lock_guard lock(mutex_);
    in_flight_ = false;
    if (!ok && !cancelled) {
        close_locked("generation failed");
        return;
    }
    if (cancelled || superseded(epoch)) {
        maybe_schedule();
        return;
    }
    for (int t = 0; t < m.joints.n_frames; ++t) {
        Frame f;
        f.index   = end_++;
        f.segment = segment;
        f.text    = text;
        f.point   = model::continuation_point(m, t, call_.tempo);
        frames_.push_back(std::move(f));
    }
    next_segment_ = segment + 1;
    changed_.notify_all();
    maybe_schedule();
}

}  // namespace phasefusion::serve
