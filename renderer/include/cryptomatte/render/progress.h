// A progress bar on a terminal: shown only once a render has run for about a second, so
// quick renders print nothing; the host decides whether the stream is a terminal at all.
#pragma once

#include <chrono>
#include <cstdio>

namespace cryptomatte::render {

class ProgressBar {
public:
    explicit ProgressBar(std::FILE* stream, double delay_seconds = 1.0);
    ~ProgressBar();  // clears the line if anything was drawn

    // Fraction done, in [0, 1].
    void update(double fraction);
    void finish();

private:
    std::FILE* stream_;
    double delay_;
    std::chrono::steady_clock::time_point start_;
    bool drawn_ = false;
    int last_percent_ = -1;
};

}  // namespace cryptomatte::render
