#include "core/progress.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>

namespace phasefusion {

ProgressBar::ProgressBar(std::string label, int64_t total, std::string unit, bool quiet)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      quiet_(quiet),
      tty_(::isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

ProgressBar::~ProgressBar() {
    if (!finished_ && tty_ && !quiet_ && done_ > 0) std::fputc('\n', stderr);
}

void ProgressBar::resume_at(int64_t n) {
    done_before_ = n;
    done_        = n;
}

void ProgressBar::advance(int64_t n, const std::string& note) {
    done_ += n;
    note_    = note;
    auto now = std::chrono::steady_clock::now();
    auto gap = tty_ ? std::chrono::milliseconds(100) : std::chrono::milliseconds(5000);
    if (now - last_draw_ >= gap) {
        last_draw_ = now;
        draw(false);
    }
}

void ProgressBar::finish() {
    if (finished_) return;
    finished_ = true;
    draw(true);
}

void ProgressBar::draw(bool final) {
    if (quiet_) return;
    double seconds       = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    double rate          = seconds > 0 ? static_cast<double>(done_ - done_before_) / seconds : 0.0;
    double eta           = rate > 0 && total_ > done_ ? static_cast<double>(total_ - done_) / rate : 0.0;
    double frac          = total_ > 0 ? static_cast<double>(done_) / static_cast<double>(total_) : 0.0;
    constexpr int kWidth = 28;
    int filled           = static_cast<int>(frac * kWidth + 0.5);
    std::string bar      = std::string(filled, '#') + std::string(kWidth - filled, '.');
    std::string line = fmt::format("{} [{}] {}/{} {:.1f} {}/s ETA {:.0f}s{}{}", label_, bar, done_, total_,
                                   rate, unit_, eta, note_.empty() ? "" : " ", note_);
    if (tty_) {
        std::fprintf(stderr, "\r\033[K%s%s", line.c_str(), final ? "\n" : "");
    } else {
        std::fprintf(stderr, "%s\n", line.c_str());
    }
    std::fflush(stderr);
}

}  // namespace phasefusion
