// Internal: split [begin, end) into contiguous ranges over a few threads; small ranges
// run inline, so a one-row pick never pays for a thread.
#pragma once

#include <algorithm>
#include <exception>
#include <thread>
#include <vector>

namespace cryptomatte::detail {

template <typename F>
void parallel_for(int begin, int end, int threads, F&& body, int min_per_thread = 16) {
    const int count = end - begin;
    const int workers = std::clamp(count / std::max(1, min_per_thread), 1, std::max(1, threads));
    if (workers <= 1) {
        if (count > 0) body(begin, end);
        return;
    }
    std::vector<std::thread> pool;
    std::vector<std::exception_ptr> errors(workers);
    for (int w = 0; w < workers; ++w) {
        const int from = begin + static_cast<int>(static_cast<long long>(count) * w / workers);
        const int to = begin + static_cast<int>(static_cast<long long>(count) * (w + 1) / workers);
        pool.emplace_back([&, w, from, to] {
            try {
                body(from, to);
            } catch (...) {
                errors[w] = std::current_exception();
            }
        });
    }
    for (std::thread& t : pool) t.join();
    for (const auto& e : errors)
        if (e) std::rethrow_exception(e);
}

}  // namespace cryptomatte::detail
