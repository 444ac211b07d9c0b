#include "model/frame_cache.h"

#include <algorithm>

#include <unistd.h>

namespace cryptomatte::viewer {

std::size_t frame_bytes(const Frame& frame) {
    std::size_t bytes = frame.image.pixels.size() * sizeof(float);
    for (const LoadedType& t : frame.cryptomattes) bytes += t.ranks->planes().size() * sizeof(float);
    return bytes;
}

std::size_t default_cache_budget() {
    const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
    const std::size_t memory = pages > 0 && page > 0 ? static_cast<std::size_t>(pages) * static_cast<std::size_t>(page)
                                                     : std::size_t(4) << 30;
    return std::min(memory / 4, std::size_t(8) << 30);
}

FrameCache::FrameCache(std::size_t budget_bytes) : budget_(budget_bytes), thread_([this] { run(); }) {}

FrameCache::~FrameCache() {
    {
        const std::lock_guard lock(mutex_);
        stop_ = true;
    }
    wake_.notify_all();
    thread_.join();
}

void FrameCache::set_frames(std::vector<std::filesystem::path> paths) {
    {
        const std::lock_guard lock(mutex_);
        paths_ = std::move(paths);
        frames_.clear();
        bytes_ = 0;
        current_ = 0;
        full_ = false;
        failed_.assign(paths_.size(), false);
        ++generation_;
    }
    wake_.notify_all();
}

void FrameCache::look_ahead_from(std::size_t index, bool loop) {
    {
        const std::lock_guard lock(mutex_);
        if (index != current_ || loop != loop_) full_ = false;
        current_ = index;
        loop_ = loop;
        trim_locked();
    }
    wake_.notify_all();
}

void FrameCache::insert(std::size_t index, CachedFrame frame) {
    const std::lock_guard lock(mutex_);
    if (index >= paths_.size() || frames_.count(index)) return;
    bytes_ += frame.bytes;
    frames_.emplace(index, std::move(frame));
    trim_locked();
}

std::optional<CachedFrame> FrameCache::find(std::size_t index) const {
    const std::lock_guard lock(mutex_);
    const auto it = frames_.find(index);
    if (it == frames_.end()) return std::nullopt;
    return it->second;
}

std::vector<bool> FrameCache::cached() const {
    const std::lock_guard lock(mutex_);
    std::vector<bool> out(paths_.size(), false);
    for (const auto& [index, frame] : frames_) out[index] = true;
    return out;
}

std::size_t FrameCache::bytes() const {
    const std::lock_guard lock(mutex_);
    return bytes_;
}

std::vector<std::size_t> FrameCache::wanted_locked() const {
    std::vector<std::size_t> order;
    const std::size_t n = paths_.size();
    for (std::size_t k = 0; k < n; ++k) {
        const std::size_t i = current_ + k;
        if (i >= n && !loop_) break;
        order.push_back(i % n);
    }
    return order;
}

// Drops the frames latest in playback order until the cache fits its budget again; a frame
// is never dropped for one further ahead.
void FrameCache::trim_locked() {
    if (bytes_ <= budget_) return;
    const std::vector<std::size_t> order = wanted_locked();
    std::vector<std::size_t> rank(paths_.size(), paths_.size());
    for (std::size_t k = 0; k < order.size(); ++k) rank[order[k]] = k;
    while (bytes_ > budget_ && !frames_.empty()) {
        auto last = frames_.begin();
        for (auto it = frames_.begin(); it != frames_.end(); ++it)
            if (rank[it->first] >= rank[last->first]) last = it;
        bytes_ -= last->second.bytes;
        frames_.erase(last);
    }
}

void FrameCache::run() {
    std::unique_lock lock(mutex_);
    for (;;) {
        // The first wanted frame that is neither held nor failed, if the budget has room for
        // about one more frame (the size of the ones held so far).
        std::optional<std::size_t> next;
        const std::size_t typical = frames_.empty() ? 0 : bytes_ / frames_.size();
        if (!stop_ && !full_ && bytes_ + typical <= budget_)
            for (std::size_t i : wanted_locked())
                if (!frames_.count(i) && !failed_[i] && !paths_[i].empty()) {
                    next = i;
                    break;
                }
        if (stop_) return;
        if (!next) {
            wake_.wait(lock);
            continue;
        }
        const std::filesystem::path path = paths_[*next];
        const std::uint64_t generation = generation_;
        lock.unlock();
        CachedFrame decoded;
        bool ok = true;
        try {
            decoded.file = std::make_shared<const CryptomatteFile>(CryptomatteFile::open(path));
            decoded.frame = std::make_shared<const Frame>(load_frame(*decoded.file));
            decoded.bytes = frame_bytes(*decoded.frame);
        } catch (const std::exception&) {
            ok = false;  // the window's own load of this frame says why
        }
        lock.lock();
        if (generation != generation_) continue;
        if (!ok) {
            failed_[*next] = true;
            continue;
        }
        if (!frames_.count(*next)) {
            bytes_ += decoded.bytes;
            frames_.emplace(*next, std::move(decoded));
            trim_locked();
            full_ = !frames_.count(*next);  // it was the farthest ahead: the cache is full
        }
    }
}

}  // namespace cryptomatte::viewer
