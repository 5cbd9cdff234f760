#include "serve/stream_registry.h"

#include <fmt/format.h>

#include <random>

namespace phasefusion::serve {

StreamRegistry::StreamRegistry(MotionStream::Scheduler scheduler, MotionStream::OnSegment on_segment,
                               const ServeLimits& limits)
    : scheduler_(std::move(scheduler)), on_segment_(std::move(on_segment)), limits_(limits) {
    reaper_ = std::thread([this] { reap(); });
}

StreamRegistry::~StreamRegistry() {
    close_all("shutting down");
    {
        std::lock_guard lock(mutex_);
        stopping_ = true;
    }
    stop_.notify_all();
    if (reaper_.joinable()) reaper_.join();
}

std::shared_ptr<MotionStream> StreamRegistry::open(const StreamCall& call) {
    std::shared_ptr<MotionStream> s;
    {
        std::lock_guard lock(mutex_);
        if (stopping_ || static_cast<int>(streams_.size()) >= limits_.max_streams) return nullptr;
        // Unguessable ids: a stream is its owner's, and the id is the only key to it.
        static thread_local std::mt19937_64 rng{std::random_device{}()};
        std::string id;
        do id = fmt::format("{:016x}", rng());
        while (streams_.count(id));
        s            = std::make_shared<MotionStream>(id, call, scheduler_, on_segment_);
        streams_[id] = s;
    }
    s->start();
    return s;
}

std::shared_ptr<MotionStream> StreamRegistry::find(const std::string& id) const {
    std::lock_guard lock(mutex_);
    const auto it = streams_.find(id);
    return it == streams_.end() ? nullptr : it->second;
}

std::shared_ptr<MotionStream> StreamRegistry::remove(const std::string& id, const std::string& reason) {
    std::shared_ptr<MotionStream> s;
    {
        std::lock_guard lock(mutex_);
        const auto it = streams_.find(id);
        if (it == streams_.end()) return nullptr;
        s = it->second;
        streams_.erase(it);
    }
    s->close(reason);
    return s;
}

void StreamRegistry::close_all(const std::string& reason) {
    std::map<std::string, std::shared_ptr<MotionStream>> all;
    {
        std::lock_guard lock(mutex_);
        all.swap(streams_);
    }
    for (auto& [_, s] : all) s->close(reason);
}

int StreamRegistry::size() const {
    std::lock_guard lock(mutex_);
    return static_cast<int>(streams_.size());
}

void StreamRegistry::reap() {
    const auto idle = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(limits_.stream_idle_timeout_s));
    std::unique_lock lock(mutex_);
    while (!stopping_) {
        stop_.wait_for(lock, std::chrono::milliseconds(500));
        for (auto it = streams_.begin(); it != streams_.end();) {
            if (it->second->idle_for(idle) || it->second->closed()) {
                it->second->close("idle timeout");
                it = streams_.erase(it);
            } else {
                ++it;
            }
        }
    }
}

}  // namespace phasefusion::serve
