// Internal: how core's fast paths report to the AcceleratorLog of the work they are part of.
#pragma once

#include <cryptomatte/accelerators.h>

namespace cryptomatte::detail {

// The log of the calling thread's work, or null.
AcceleratorLog* current_accelerator_log() noexcept;

// Makes `log` the calling thread's while it lives (core's pool runs a caller's chunks so).
class AdoptAcceleratorLog {
public:
    explicit AdoptAcceleratorLog(AcceleratorLog* log) noexcept;
    ~AdoptAcceleratorLog();
    AdoptAcceleratorLog(const AdoptAcceleratorLog&) = delete;
    AdoptAcceleratorLog& operator=(const AdoptAcceleratorLog&) = delete;

private:
    AcceleratorLog* previous_;
};

// Gives a report to the current log, if any. Never throws.
void report_accelerator(std::string_view accelerator, const std::string& file, std::string_view decline = {},
                        std::string detail = {}) noexcept;

}  // namespace cryptomatte::detail
