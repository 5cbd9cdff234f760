#pragma once

#include <chrono>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace phasefusion::serve {

// Counters for GET /metrics: requests by route and status, and the latency of generation jobs
// (submission to result: the queue wait and the generation) over the last kWindow jobs.
class ServerMetrics {
  public:
    static constexpr size_t kWindow = 1024;

    void count_request(const std::string& route, int status);
    void record_generate(double milliseconds, bool ok);
    void count_frames_sent(long n);
    // A job stopped because nobody waits for it any more (its request timed out).
    void count_cancelled();
    // The counters, with the caller's gauges (queue, streams) merged in at the top level.
    nlohmann::json to_json(const nlohmann::json& gauges) const;

  private:
    mutable std::mutex mutex_;
    const std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
    long total_ = 0, generated_ = 0, generate_errors_ = 0, cancelled_ = 0, frames_sent_ = 0;
    std::map<std::string, long> by_route_, by_status_;
    std::vector<double> latencies_;  // a ring of kWindow
    size_t next_ = 0;
};

// The p-th percentile (0..100) of `values` by linear interpolation between order statistics; 0
// for none.
double percentile(std::vector<double> values, double p);

}  // namespace phasefusion::serve
