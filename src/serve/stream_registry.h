#pragma once

#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "serve/motion_stream.h"
#include "serve/serve_limits.h"

namespace phasefusion::serve {

inline constexpr size_t kStreamIdBytes = 16;
// 32 lowercase hex digits from getrandom(2).
std::string new_stream_id();
bool is_stream_id(const std::string& s);

// The open streams by id, at most limits.max_streams, and the thread that closes those idle for
// limits.stream_idle_timeout_s.
class StreamRegistry {
  public:
    // The reaper looks every `reap_interval`.
    StreamRegistry(MotionStream::Scheduler scheduler, MotionStream::OnSegment on_segment,
                   const ServeLimits& limits,
                   std::chrono::milliseconds reap_interval = std::chrono::milliseconds(500));
    ~StreamRegistry();  // close_all
    StreamRegistry(const StreamRegistry&)            = delete;
    StreamRegistry& operator=(const StreamRegistry&) = delete;

    // Null when max_streams are open.
    std::shared_ptr<MotionStream> open(const StreamCall& call);
    std::shared_ptr<MotionStream> find(const std::string& id) const;
    // Closes and forgets it; null if there is no such stream.
    std::shared_ptr<MotionStream> remove(const std::string& id, const std::string& reason);
    void close_all(const std::string& reason);
    int size() const;

  private:
    void reap();

    MotionStream::Scheduler scheduler_;
    MotionStream::OnSegment on_segment_;
    const ServeLimits limits_;
    const std::chrono::milliseconds reap_interval_;
    mutable std::mutex mutex_;
    std::condition_variable stop_;
    std::map<std::string, std::shared_ptr<MotionStream>> streams_;
    bool stopping_ = false;
    std::thread reaper_;
};

}  // namespace phasefusion::serve
