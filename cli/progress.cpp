#include "progress.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <unistd.h>

namespace cryptomatte::cli {

bool stderr_is_terminal() { return ::isatty(STDERR_FILENO) == 1; }

void write_stderr(std::string_view text) {
    std::fwrite(text.data(), 1, text.size(), stderr);
    std::fflush(stderr);
}

std::string format_duration(std::chrono::seconds duration) {
    const long long s = std::max<long long>(0, duration.count());
    if (s >= 3600) return fmt::format("{}:{:02d}:{:02d}", s / 3600, s / 60 % 60, s % 60);
    return fmt::format("{}:{:02d}", s / 60, s % 60);
}

ProgressBar::ProgressBar(std::size_t total, ProgressOptions options)
    : total_(total),
      options_(std::move(options)),
      enabled_(!options_.quiet && options_.is_terminal && options_.is_terminal()),
      start_(options_.now()) {}

ProgressBar::~ProgressBar() { finish(); }

std::string ProgressBar::line() const {
    using namespace std::chrono;
    const auto elapsed = duration_cast<milliseconds>(options_.now() - start_);
    const std::size_t done = std::min(done_, total_);
    const std::size_t width = static_cast<std::size_t>(std::max(1, options_.bar_width));
    const std::size_t filled = total_ ? done * width / total_ : width;
    const std::size_t percent = total_ ? done * 100 / total_ : 100;

    std::string eta = "--:--";
    if (done == total_) {
        eta = format_duration(seconds(0));
    } else if (done > 0) {
        // The mean time per frame so far, rounded up so a remaining frame never shows 0:00.
        const long long left_ms = elapsed.count() * static_cast<long long>(total_ - done) /
                                  static_cast<long long>(done);
        eta = format_duration(seconds((left_ms + 999) / 1000));
    }

    std::string text;
    if (!options_.label.empty()) text = options_.label + " ";
    text += fmt::format("[{}{}] {}/{} {:3d}%  elapsed {}  ETA {}", std::string(filled, '#'),
                        std::string(width - filled, '-'), done, total_, percent,
                        format_duration(duration_cast<seconds>(elapsed)), eta);
    if (failed_ > 0) text += fmt::format("  {} failed", failed_);
    return text;
}

void ProgressBar::draw() {
    const std::string text = line();
    // Pad over what a longer previous line left on screen.
    const std::size_t pad = visible_ > text.size() ? visible_ - text.size() : 0;
    options_.write(fmt::format("\r{}{:{}}", text, "", pad));
    visible_ = text.size() + pad;
    last_draw_ = options_.now();
    drawn_once_ = true;
}

void ProgressBar::update(std::size_t done, std::size_t failed) {
    done_ = done;
    failed_ = failed;
    if (!enabled_ || finished_) return;
    if (drawn_once_ && options_.now() - last_draw_ < options_.min_interval) return;
    draw();
}

void ProgressBar::clear() {
    if (!enabled_ || visible_ == 0) return;
    options_.write(fmt::format("\r{:{}}\r", "", visible_));
    visible_ = 0;
}

void ProgressBar::finish() {
    if (finished_) return;
    finished_ = true;
    if (!enabled_) return;
    draw();
    options_.write("\n");
    visible_ = 0;
}

}  // namespace cryptomatte::cli
