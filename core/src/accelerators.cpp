#include <cryptomatte/accelerators.h>

#include "accelerator_log.h"

#include <fmt/format.h>

#include <algorithm>

namespace cryptomatte {

namespace {
thread_local AcceleratorLog* current_log = nullptr;
}  // namespace

std::string AcceleratorReport::text() const {
    if (used()) return fmt::format("{}: used", accelerator);
    return fmt::format("{}: declined ({}): {}", accelerator, decline, detail);
}

AcceleratorLog::AcceleratorLog() : outer_(current_log) { current_log = this; }

AcceleratorLog::~AcceleratorLog() { current_log = outer_; }

void AcceleratorLog::add(const AcceleratorReport& report) {
    {
        const std::lock_guard lock(mutex_);
        if (std::find(reports_.begin(), reports_.end(), report) == reports_.end()) reports_.push_back(report);
    }
    if (outer_) outer_->add(report);
}

std::vector<AcceleratorReport> AcceleratorLog::reports() const {
    const std::lock_guard lock(mutex_);
    return reports_;
}

std::vector<AcceleratorReport> AcceleratorLog::reports(std::string_view accelerator) const {
    std::vector<AcceleratorReport> some;
    for (AcceleratorReport& r : reports())
        if (r.accelerator == accelerator) some.push_back(std::move(r));
    return some;
}

namespace detail {

AcceleratorLog* current_accelerator_log() noexcept { return current_log; }

AdoptAcceleratorLog::AdoptAcceleratorLog(AcceleratorLog* log) noexcept : previous_(current_log) {
    current_log = log;
}

AdoptAcceleratorLog::~AdoptAcceleratorLog() { current_log = previous_; }

void report_accelerator(std::string_view accelerator, const std::string& file, std::string_view decline,
                        std::string detail) noexcept {
    AcceleratorLog* log = current_log;
    if (!log) return;
    try {
        log->add({std::string(accelerator), file, std::string(decline), std::move(detail)});
    } catch (...) {
        // Out of memory while reporting: the work itself goes on.
    }
}

}  // namespace detail

}  // namespace cryptomatte
