// A worker thread's queue of one: a new request replaces the one still waiting, so the worker
// always takes up the latest. The owners (FrameLoader, OutlineBuilder) number their requests
// and tell a superseded one by its number.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <utility>

namespace cryptomatte::viewer {

template <typename Request>
class JobQueue {
public:
    using Job = std::pair<std::uint64_t, Request>;

    void push(std::uint64_t id, Request request) {
        {
            const std::lock_guard lock(mutex_);
            pending_.emplace(id, std::move(request));
        }
        wake_.notify_all();
    }

    // On the worker: waits for a job and marks the worker running; nothing once stop() was called.
    std::optional<Job> pop() {
        std::unique_lock lock(mutex_);
        running_ = false;
        wake_.wait(lock, [this] { return stop_ || pending_.has_value(); });
        if (stop_) return std::nullopt;
        std::optional<Job> job = std::move(pending_);
        pending_.reset();
        running_ = true;
        return job;
    }

    // The job's last word is out: idle from here on, before the host hears of it, so a host that
    // asks busy() then never sees the worker still winding down.
    void idle() {
        const std::lock_guard lock(mutex_);
        running_ = false;
    }

    void stop() {
        {
            const std::lock_guard lock(mutex_);
            stop_ = true;
            pending_.reset();
        }
        wake_.notify_all();
    }

    // A job is waiting or running.
    bool busy() const {
        const std::lock_guard lock(mutex_);
        return running_ || pending_.has_value();
    }

private:
    mutable std::mutex mutex_;
    std::condition_variable wake_;
    std::optional<Job> pending_;
    bool stop_ = false;
    bool running_ = false;
};

}  // namespace cryptomatte::viewer
