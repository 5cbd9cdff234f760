#include "serve/server_metrics.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace phasefusion::serve {

void ServerMetrics::count_request(const std::string& route, int status) {
    std::lock_guard lock(mutex_);
    ++total_;
    ++by_route_[route];
    ++by_status_[std::to_string(status)];
}

void ServerMetrics::record_generate(double ms, bool ok) {
    std::lock_guard lock(mutex_);
    if (!ok) {
        ++generate_errors_;
        return;
    }
    ++generated_;
    if (latencies_.size() < kWindow) {
        latencies_.push_back(ms);
    } else {
        latencies_[next_] = ms;
        next_             = (next_ + 1) % kWindow;
    }
}

void ServerMetrics::count_cancelled() {
    std::lock_guard lock(mutex_);
    ++cancelled_;
}

void ServerMetrics::count_frames_sent(long n) {
    std::lock_guard lock(mutex_);
    frames_sent_ += n;
}

nlohmann::json ServerMetrics::to_json(const nlohmann::json& gauges) const {
    std::lock_guard lock(mutex_);
    const double uptime = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
    const double mean   = latencies_.empty() ? 0
                                             : std::accumulate(latencies_.begin(), latencies_.end(), 0.0) /
                                                 static_cast<double>(latencies_.size());
    const double max    = latencies_.empty() ? 0 : *std::max_element(latencies_.begin(), latencies_.end());
    nlohmann::json j    = {
           {"uptime_s", uptime},
           {"requests", {{"total", total_}, {"by_route", by_route_}, {"by_status", by_status_}}},
           {"generate",
            {{"count", generated_},
             {"errors", generate_errors_},
             {"cancelled", cancelled_},
             {"latency_ms",
              {{"p50", percentile(latencies_, 50)},
               {"p99", percentile(latencies_, 99)},
               {"mean", mean},
               {"max", max}}}}},
    };
    for (const auto& [k, v] : gauges.items()) j[k] = v;
    if (j.contains("streams")) j["streams"]["frames_sent"] = frames_sent_;
    return j;
}

double percentile(std::vector<double> v, double p) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const double r  = std::clamp(p, 0.0, 100.0) / 100.0 * static_cast<double>(v.size() - 1);
    const size_t lo = static_cast<size_t>(std::floor(r)), hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (r - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

}  // namespace phasefusion::serve
