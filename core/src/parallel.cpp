#include <cryptomatte/parallel.h>

#include "accelerator_log.h"

#include <ImfThreading.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace cryptomatte {

namespace {

int hardware_threads() noexcept { return static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

// One parallel_chunks call. Participants (the caller, and pool workers holding a ticket)
// take chunk numbers from `next` until none are left; `settled` counts the chunks taken,
// run or (after a failure) skipped, so the caller knows when nothing is still running.
struct Job {
    const std::function<void(int, int, int)>* body = nullptr;
    int begin = 0;
    int end = 0;
    int grain = 1;
    int chunks = 0;
    std::atomic<int> next{0};
    std::atomic<int> slots{0};
    std::atomic<bool> failed{false};
    AcceleratorLog* log = nullptr;  // the caller's: its chunks report there, on any thread

    std::mutex mutex;
    std::condition_variable all_settled;
    int settled = 0;  // guarded by mutex
    std::exception_ptr error;

    void participate() {
        const detail::AdoptAcceleratorLog adopted(log);
        int slot = -1;
        for (;;) {
            const int chunk = next.fetch_add(1);
            if (chunk >= chunks) return;
            if (slot < 0) slot = slots.fetch_add(1);  // only threads that run a chunk take one
            if (!failed.load()) {
                const int from = begin + chunk * grain;
                const int to = std::min(end, from + grain);
                try {
                    (*body)(from, to, slot);
                } catch (...) {
                    const std::lock_guard lock(mutex);
                    if (!error) error = std::current_exception();
                    failed = true;
                }
            }
            const std::lock_guard lock(mutex);
            if (++settled == chunks) all_settled.notify_all();
        }
    }
};

// Workers wait for tickets: a ticket asks one more thread to help with a job. A ticket that
// arrives after its job ran out of chunks costs one look at an atomic. The pool starts with a
// worker per core but one (the caller is one more) and grows, up to a cap, when one call asks
// for more threads than that (--parallel-frames 8 on a 2-core machine still runs 8 at once).
class Pool {
public:
    static Pool& shared() {
        static Pool pool(std::max(1, hardware_threads() - 1));
        return pool;
    }

    void help(const std::shared_ptr<Job>& job, int tickets) {
        {
            const std::lock_guard lock(mutex_);
            for (int i = 0; i < tickets; ++i) queue_.push_back(job);
            constexpr int kMaxWorkers = 256;
            while (static_cast<int>(workers_.size()) < std::min(tickets, kMaxWorkers))
                workers_.emplace_back([this] { run(); });
        }
        if (tickets == 1) wake_.notify_one();
        else wake_.notify_all();
    }

    ~Pool() {
        {
            const std::lock_guard lock(mutex_);
            stop_ = true;
        }
        wake_.notify_all();
        for (std::thread& t : workers_) t.join();
    }

private:
    explicit Pool(int workers) {
        for (int i = 0; i < workers; ++i) workers_.emplace_back([this] { run(); });
    }

    void run() {
        for (;;) {
            std::shared_ptr<Job> job;
            {
                std::unique_lock lock(mutex_);
                wake_.wait(lock, [this] { return stop_ || !queue_.empty(); });
                if (queue_.empty()) return;  // stopping
                job = std::move(queue_.front());
                queue_.pop_front();
            }
            job->participate();
        }
    }

    std::mutex mutex_;
    std::condition_variable wake_;
    std::deque<std::shared_ptr<Job>> queue_;
    bool stop_ = false;
    std::vector<std::thread> workers_;
};

}  // namespace

int thread_count(int threads) noexcept { return threads > 0 ? threads : hardware_threads(); }

void parallel_chunks(int begin, int end, int grain, int threads,
                     const std::function<void(int, int, int)>& body) {
    if (end <= begin) return;
    grain = std::max(1, grain);
    const long long chunks = (static_cast<long long>(end) - begin + grain - 1) / grain;
    const int helpers = static_cast<int>(std::min<long long>(thread_count(threads), chunks)) - 1;
    if (helpers <= 0) {
        for (long long from = begin; from < end; from += grain)
            body(static_cast<int>(from), static_cast<int>(std::min<long long>(end, from + grain)), 0);
        return;
    }
    auto job = std::make_shared<Job>();
    job->body = &body;
    job->begin = begin;
    job->end = end;
    job->grain = grain;
    job->chunks = static_cast<int>(chunks);
    job->log = detail::current_accelerator_log();
    Pool::shared().help(job, helpers);
    job->participate();
    std::unique_lock lock(job->mutex);
    job->all_settled.wait(lock, [&] { return job->settled == job->chunks; });
    if (job->error) std::rethrow_exception(job->error);
}

void init_openexr_threads(int threads) {
    static std::once_flag once;
    std::call_once(once, [threads] { Imf::setGlobalThreadCount(thread_count(threads)); });
}

}  // namespace cryptomatte
