// Frames of a sequence decoded ahead, in the background, into a cache bounded in bytes, so
// playback and scrubbing show a frame the moment it is asked for. The frames are whole
// (load_frame: beauty, other channels, every usable type), shared read-only with the model.
// Qt-free: the window asks and takes; the cache never calls back.
#pragma once

#include <cryptomatte/file.h>
#include <cryptomatte/frame.h>

#include <condition_variable>
#include <cstddef>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

namespace cryptomatte::viewer {

// A quarter of the machine's memory, at most 8 GB: the default budget.
std::size_t default_cache_budget();

struct CachedFrame {
    std::shared_ptr<const CryptomatteFile> file;
    std::shared_ptr<const Frame> frame;
    std::size_t bytes = 0;
};

// The bytes a frame holds in memory: its image channels and the planes of every type's ranks.
std::size_t frame_bytes(const Frame& frame);

class FrameCache {
public:
    // At most `budget_bytes` of frames are kept; the frames farthest ahead of the one shown are
    // dropped first.
    explicit FrameCache(std::size_t budget_bytes);
    ~FrameCache();  // stops and joins the decoding thread
    FrameCache(const FrameCache&) = delete;
    FrameCache& operator=(const FrameCache&) = delete;

    // A new sequence: forgets every frame. `paths[i]` is frame index i; an empty path is a
    // frame not on disk, never decoded.
    void set_frames(std::vector<std::filesystem::path> paths);
    // The frame shown: decode ahead from it, in playback order (wrapping at the end when
    // `loop`), as far as the budget allows.
    void look_ahead_from(std::size_t index, bool loop);
    // A frame loaded elsewhere (the window's own loader), kept like a decoded one.
    void insert(std::size_t index, CachedFrame frame);

    std::optional<CachedFrame> find(std::size_t index) const;
    std::vector<bool> cached() const;  // per frame index
    std::size_t bytes() const;
    std::size_t budget() const noexcept { return budget_; }

private:
    void run();
    // The frame indices in the order they should be held: from the one shown onwards.
    std::vector<std::size_t> wanted_locked() const;
    void trim_locked();

    const std::size_t budget_;
    mutable std::mutex mutex_;
    std::condition_variable wake_;
    std::vector<std::filesystem::path> paths_;
    std::map<std::size_t, CachedFrame> frames_;
    std::size_t bytes_ = 0;
    std::size_t current_ = 0;
    bool loop_ = true;
    std::uint64_t generation_ = 0;  // bumped by set_frames, so a decode of the old sequence is dropped
    std::vector<bool> failed_;      // frames that could not be decoded: not retried
    bool full_ = false;             // the last decoded frame did not fit: wait for the next look ahead
    bool stop_ = false;
    std::thread thread_;
};

}  // namespace cryptomatte::viewer
