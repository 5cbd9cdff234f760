#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace phasefusion {

// A progress bar on stderr with rate and ETA. On a terminal it redraws one line; elsewhere (CI,
// logs) it prints a plain line at most every few seconds so logs stay short. Quiet prints nothing.
class ProgressBar {
  public:
    ProgressBar(std::string label, int64_t total, std::string unit = "it", bool quiet = false);
    ~ProgressBar();

    void advance(int64_t n = 1, const std::string& note = "");
    // Marks `n` units as done before this run (a resumed training): they fill the bar but do not
    // count towards the rate or the ETA.
    void resume_at(int64_t n);
    void finish();

  private:
    void draw(bool final);

    std::string label_, unit_, note_;
    int64_t total_, done_ = 0, done_before_ = 0;
    bool quiet_, tty_, finished_            = false;
    std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace phasefusion
