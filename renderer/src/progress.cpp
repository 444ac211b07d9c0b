#include <cryptomatte/render/progress.h>

#include <fmt/format.h>

#include <algorithm>
#include <string>

namespace cryptomatte::render {

ProgressBar::ProgressBar(std::FILE* stream, double delay_seconds)
    : stream_(stream), delay_(delay_seconds), start_(std::chrono::steady_clock::now()) {}

ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::update(double fraction) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (elapsed < delay_) return;
    const int percent = std::clamp(int(fraction * 100.0), 0, 100);
    if (percent == last_percent_ && drawn_) return;
    last_percent_ = percent;
    constexpr int kWidth = 40;
    const int filled = percent * kWidth / 100;
    const double remaining = fraction > 0.0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
    fmt::print(stream_, "\r[{}{}] {:3d}%  {:.1f} s, about {:.1f} s left ",
               std::string(std::size_t(filled), '#'),
               std::string(std::size_t(kWidth - filled), '.'), percent, elapsed, remaining);
    std::fflush(stream_);
    drawn_ = true;
}

void ProgressBar::finish() {
    if (!drawn_) return;
    fmt::print(stream_, "\r{}\r", std::string(80, ' '));
    std::fflush(stream_);
    drawn_ = false;
}

}  // namespace cryptomatte::render
