#include "serve/stream_registry.h"

#include <fmt/format.h>
#include <sys/random.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <vector>

#include "core/error.h"

namespace phasefusion::serve {

std::string new_stream_id() {
    // The id is the only key to a stream, so it comes from the kernel's CSPRNG: 128 bits that no
    // id seen before helps to guess.
    unsigned char bytes[kStreamIdBytes];
    size_t got = 0;
    while (got < sizeof bytes) {
        const ssize_t n = getrandom(bytes + got, sizeof bytes - got, 0);
        if (n < 0 && errno == EINTR) continue;
        PF_CHECK(n > 0, "getrandom failed: {}", std::strerror(errno));
        got += static_cast<size_t>(n);
    }
    std::string id;
    id.reserve(2 * sizeof bytes);
    for (unsigned char b : bytes) id += fmt::format("{:02x}", b);
    return id;
}

bool is_stream_id(const std::string& s) {
    return s.size() == 2 * kStreamIdBytes && std::all_of(s.begin(), s.end(), [](char c) {
               return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
           });
}

StreamRegistry::StreamRegistry(MotionStream::Scheduler scheduler, MotionStream::OnSegment on_segment,
                               const ServeLimits& limits, std::chrono::milliseconds reap_interval)
    : scheduler_(std::move(scheduler)),
      on_segment_(std::move(on_segment)),
      limits_(limits),
      reap_interval_(reap_interval) {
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
        std::string id;
        do id = new_stream_id();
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
        stop_.wait_for(lock, reap_interval_);
        if (stopping_) break;
        // The streams are asked outside the registry's lock: a stream busy with its own lock must
        // never stall the routes that only look a stream up.
        std::vector<std::shared_ptr<MotionStream>> all;
        for (const auto& [_, s] : streams_) all.push_back(s);
        lock.unlock();
        std::vector<std::shared_ptr<MotionStream>> ended;
        for (const auto& s : all)
            if (s->closed() || s->idle_for(idle)) ended.push_back(s);
        for (const auto& s : ended) s->close("idle timeout");  // no-op for those already closed
        lock.lock();
        for (const auto& s : ended)
            if (auto it = streams_.find(s->id()); it != streams_.end() && it->second == s) streams_.erase(it);
    }
}

}  // namespace phasefusion::serve
