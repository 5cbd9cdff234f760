#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "serve/generation_worker.h"

namespace phasefusion::serve {

// A bounded queue of generation jobs and the worker threads that run them, one GenerationWorker
// (its own copy of the model) each. A job that throws is caught (and logged); the worker goes on.
class JobQueue {
  public:
    using Job = std::function<void(const GenerationWorker&)>;
    enum class Submitted { Accepted, Full, Stopped };

    JobQueue(std::vector<std::unique_ptr<GenerationWorker>> workers, int capacity);
    ~JobQueue();  // stop()
    JobQueue(const JobQueue&)            = delete;
    JobQueue& operator=(const JobQueue&) = delete;

    // `priority` (stream segments, which a listener is waiting on): ahead of the others and not
    // counted against the capacity (the number of streams bounds them).
    Submitted submit(Job job, bool priority = false);
    // Stops taking jobs, runs those already queued, joins the workers. Idempotent.
    void stop();

    int length() const;  // waiting
    int busy() const;    // running
    int capacity() const { return capacity_; }
    int workers() const { return static_cast<int>(workers_.size()); }
    long rejected() const;

  private:
    void work(size_t index);

    std::vector<std::unique_ptr<GenerationWorker>> workers_;
    const int capacity_;
    mutable std::mutex mutex_;
    std::condition_variable ready_;
    std::deque<Job> jobs_;
    int n_normal_ = 0, busy_ = 0;
    long rejected_ = 0;
    bool stopping_ = false;
    std::vector<std::thread> threads_;
};

}  // namespace phasefusion::serve
