#pragma once

// Generation workers for the server's tests: one that makes trivial motion without a model, with
// faults on demand, and one that wraps the real model and fails or stalls on prompts that ask.
#include <atomic>
#include <chrono>
#include <memory>
#include <string>

#include "serve/generation_worker.h"

namespace phasefusion::test {

// What a FakeWorker does for each request, beside making motion.
struct FakeBehaviour {
    bool fail                           = false;  // throw instead of answering
    std::chrono::milliseconds step_time = std::chrono::milliseconds(0);
    std::atomic<int> calls{0};
    std::atomic<int> steps_run{0};
};

// Motion of 263 zero features and a pelvis that walks 1 cm a frame along +z, at the request's
// fps; calls the request's on_step once per step (where a server's cancellation takes effect).
class FakeWorker final : public serve::GenerationWorker {
  public:
    explicit FakeWorker(std::shared_ptr<FakeBehaviour> b) : b_(std::move(b)) {}

    model::GeneratedMotion generate(const model::GenerateRequest& q) const override;
    model::GeneratedMotion continue_motion(const model::ContinuationPoint& from,
                                           const model::PromptSegment& next,
                                           const model::GenerateRequest& q) const override;
    const model::ModelInfo& info() const override;
    int feature_dim() const override { return 263; }

  private:
    model::GeneratedMotion make(int n_frames, const model::GenerateRequest& q, double z0) const;
    std::shared_ptr<FakeBehaviour> b_;
};

// The real model, except that a prompt containing "FAIL" throws and one containing "STALL" steps
// (calling on_step every 20 ms) for up to a minute: a generation that is long, but cancellable.
class FaultyModelWorker final : public serve::GenerationWorker {
  public:
    explicit FaultyModelWorker(std::unique_ptr<serve::GenerationWorker> real) : real_(std::move(real)) {}

    model::GeneratedMotion generate(const model::GenerateRequest& q) const override;
    model::GeneratedMotion continue_motion(const model::ContinuationPoint& from,
                                           const model::PromptSegment& next,
                                           const model::GenerateRequest& q) const override;
    const model::ModelInfo& info() const override { return real_->info(); }
    int feature_dim() const override { return real_->feature_dim(); }
    static std::atomic<int>& stalled_steps();

  private:
    void fault(const std::string& text, const model::GenerateRequest& q) const;
    std::unique_ptr<serve::GenerationWorker> real_;
};

}  // namespace phasefusion::test
