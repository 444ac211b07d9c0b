// The progress bar of a batch on stderr: frame count, percentage, elapsed time and ETA,
// redrawn in place with '\r'. Shown only on a terminal and not with --quiet, so logs and
// pipes never see it. Not thread-safe: the batch runner calls it under its lock.
#pragma once

#include <chrono>
#include <cstddef>
#include <functional>
#include <string>
#include <string_view>

namespace cryptomatte::cli {

using ProgressClock = std::chrono::steady_clock;

// isatty(2).
bool stderr_is_terminal();
// fwrite to stderr.
void write_stderr(std::string_view text);

struct ProgressOptions {
    std::string label;   // shown first, e.g. "extract"
    bool quiet = false;  // --quiet: never shown
    // Injectable so tests can force the bar on and capture it.
    std::function<bool()> is_terminal = stderr_is_terminal;
    std::function<void(std::string_view)> write = write_stderr;
    std::function<ProgressClock::time_point()> now = ProgressClock::now;
    // At most 10 redraws a second; a bar that redraws per frame would flood a terminal.
    std::chrono::milliseconds min_interval{100};
    int bar_width = 20;
};

class ProgressBar {
public:
    // Starts the clock; draws nothing yet.
    ProgressBar(std::size_t total, ProgressOptions options = {});
    ~ProgressBar();  // finish()
    ProgressBar(const ProgressBar&) = delete;
    ProgressBar& operator=(const ProgressBar&) = delete;

    // Terminal, not quiet (decided once, at construction).
    bool enabled() const noexcept { return enabled_; }

    // Records the counts and redraws unless the last redraw was under min_interval ago.
    void update(std::size_t done, std::size_t failed = 0);
    // Erases the bar so other lines can be printed; the next update() draws it again.
    void clear();
    // Draws the final state whatever the throttle says, then a newline; once.
    void finish();

    // The bar's text for the current counts, without '\r': e.g.
    // "extract [######--------------] 3/10  30%  elapsed 0:06  ETA 0:14"
    std::string line() const;

private:
    void draw();

    std::size_t total_;
    ProgressOptions options_;
    bool enabled_;
    ProgressClock::time_point start_;
    ProgressClock::time_point last_draw_{};
    bool drawn_once_ = false;
    std::size_t visible_ = 0;  // characters of bar on screen now, 0 when cleared
    std::size_t done_ = 0;
    std::size_t failed_ = 0;
    bool finished_ = false;
};

// "0:07", "12:34", "1:02:03".
std::string format_duration(std::chrono::seconds duration);

}  // namespace cryptomatte::cli
