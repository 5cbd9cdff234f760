#include "serve/job_queue.h"

#include "core/error.h"
#include "core/log.h"

namespace phasefusion::serve {

JobQueue::JobQueue(std::vector<std::unique_ptr<GenerationWorker>> workers, int capacity)
    : workers_(std::move(workers)), capacity_(capacity) {
    PF_CHECK(!workers_.empty(), "a job queue needs a worker");
    for (size_t i = 0; i < workers_.size(); ++i) threads_.emplace_back([this, i] { work(i); });
}

JobQueue::~JobQueue() {
    stop();
}

JobQueue::Submitted JobQueue::submit(Job job, bool priority) {
    std::lock_guard lock(mutex_);
    if (stopping_) return Submitted::Stopped;
    if (priority) {
        // Behind the other priority jobs, ahead of the rest; marked so the worker does not count it.
        auto it = jobs_.begin() + (static_cast<long>(jobs_.size()) - n_normal_);
        jobs_.insert(it, std::move(job));
    } else {
        if (n_normal_ >= capacity_) {
            ++rejected_;
            return Submitted::Full;
        }
        jobs_.push_back(std::move(job));
        ++n_normal_;
    }
    ready_.notify_one();
    return Submitted::Accepted;
}

void JobQueue::stop() {
    {
        std::lock_guard lock(mutex_);
        if (stopping_ && threads_.empty()) return;
        stopping_ = true;
    }
    ready_.notify_all();
    for (auto& t : threads_)
        if (t.joinable()) t.join();
    threads_.clear();
}

void JobQueue::work(size_t index) {
    for (;;) {
        Job job;
        {
            std::unique_lock lock(mutex_);
            ready_.wait(lock, [&] { return stopping_ || !jobs_.empty(); });
            if (jobs_.empty()) return;  // stopping, and the queue is drained
            // The normal jobs are the last n_normal_ of the deque.
            if (static_cast<int>(jobs_.size()) <= n_normal_) --n_normal_;
            job = std::move(jobs_.front());
            jobs_.pop_front();
            ++busy_;
        }
        try {
            job(*workers_[index]);
        } catch (const std::exception& e) {
            log::warn("serve", "a job failed: {}", e.what());
        }
        std::lock_guard lock(mutex_);
        --busy_;
    }
}

int JobQueue::length() const {
    std::lock_guard lock(mutex_);
    return static_cast<int>(jobs_.size());
}

int JobQueue::busy() const {
    std::lock_guard lock(mutex_);
    return busy_;
}

long JobQueue::rejected() const {
    std::lock_guard lock(mutex_);
    return rejected_;
}

}  // namespace phasefusion::serve
