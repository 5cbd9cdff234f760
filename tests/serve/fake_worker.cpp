#include "serve/fake_worker.h"

#include <thread>

#include "core/error.h"

namespace phasefusion::test {

model::GeneratedMotion FakeWorker::make(int n, const model::GenerateRequest& q, double z0) const {
    ++b_->calls;
    for (int s = 0; s < q.steps; ++s) {
        if (b_->step_time.count() > 0) std::this_thread::sleep_for(b_->step_time);
        ++b_->steps_run;
        if (q.on_step) q.on_step(s + 1, q.steps);
    }
    if (b_->fail) throw Error(ErrorKind::Internal, {}, "the fake worker fails, as asked");
    model::GeneratedMotion m;
    m.fps      = q.fps;
    m.features = motion::FeatureFrames(n, 263);
    m.joints   = motion::JointPositions(n, 22);
    for (int t = 0; t < n; ++t)
        for (int j = 0; j < 22; ++j) m.joints.set(t, j, {0.0, 0.9, z0 + 0.01 * (t + 1)});
    return m;
}

model::GeneratedMotion FakeWorker::generate(const model::GenerateRequest& q) const {
    return make(q.segments.at(0).n_frames, q, -0.01);
}

model::GeneratedMotion FakeWorker::continue_motion(const model::ContinuationPoint& from,
                                                   const model::PromptSegment& next,
                                                   const model::GenerateRequest& q) const {
    return make(next.n_frames, q, from.joints.at(0, 0).z);
}

const model::ModelInfo& FakeWorker::info() const {
    static const model::ModelInfo i = [] {
        model::ModelInfo m;
        m.name = "fake";
        return m;
    }();
    return i;
}

std::atomic<int>& FaultyModelWorker::stalled_steps() {
    static std::atomic<int> n{0};
    return n;
}

void FaultyModelWorker::fault(const std::string& text, const model::GenerateRequest& q) const {
    if (text.find("FAIL") != std::string::npos)
        throw Error(ErrorKind::Internal, {}, "the faulty worker fails, as asked");
    if (text.find("STALL") != std::string::npos) {
        for (int s = 0; s < 3000; ++s) {
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
            ++stalled_steps();
            if (q.on_step) q.on_step(s + 1, 3000);
        }
    }
}

model::GeneratedMotion FaultyModelWorker::generate(const model::GenerateRequest& q) const {
    for (const auto& s : q.segments) fault(s.text, q);
    return real_->generate(q);
}

model::GeneratedMotion FaultyModelWorker::continue_motion(const model::ContinuationPoint& from,
                                                          const model::PromptSegment& next,
                                                          const model::GenerateRequest& q) const {
    fault(next.text, q);
    return real_->continue_motion(from, next, q);
}

}  // namespace phasefusion::test
