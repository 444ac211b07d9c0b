// Loading in the background, in stages, so the UI never waits and a 4K file shows a whole
// (coarse) frame well before all its ranks are decoded:
//
//   Opened    headers and manifests (CryptomatteFile::open)
//   Band      rows of the chosen type (read_ranks) with their preview colours
//             (compute_preview): every 16th band of band_rows() rows first, so a sixteenth of
//             the work covers the whole frame coarsely, then the 8th ones between them, then
//             the runs of 7 bands left, top to bottom, each in one read so OpenEXR inflates
//             many chunks at once
//   Ranks     every band: the chosen type is in memory; picking and mattes work
//   Complete  the whole frame (load_frame): beauty, other channels, every usable type (or, for
//             Scope::Shown, what the request asked for)
//   Failed    the cryptomatte::Error text
//
// A file whose only types have half-float ranks is decoded anyway when its IDs survived the
// rounding (check_half_ids), with the warning; when they overflowed, it completes with the
// beauty alone and the reason as its notice.
//
// Small files skip the bands. A new request supersedes the running one, which stops at its
// next band; nothing of a superseded request is published after load() returns, so updates
// arrive in request order and a stale load never replaces a newer one.
#pragma once

#include "model/job_queue.h"

#include <cryptomatte/frame.h>

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace cryptomatte::viewer {

// The type a view opens on: `preferred` when the file has it usable (a sequence keeps its type);
// else, among the usable types, the one with the most names, an *Object* type (any case) when
// there is one: so an Arnold file opens on crypto_object, not on crypto_asset's one black name.
// Null when no type is usable.
const CryptomatteType* choose_type(const CryptomatteFile& file, const std::string& preferred);

struct LoadRequest {
    std::filesystem::path path;
    std::string type;  // preferred type; choose_type's when empty or absent
    enum class Progressive { Auto, Always, Never } progressive = Progressive::Auto;
    // Everything: the load ends with the whole frame (beauty, other channels, every usable
    // type). Shown: the chosen type alone, with the image channels when `image_channels`;
    // for --screenshot, which shows one view and quits, so reading the rest would be waste.
    enum class Scope { Everything, Shown } scope = Scope::Everything;
    bool image_channels = true;
};

struct LoadUpdate {
    enum class Kind { Opened, Band, Ranks, Complete, Failed };
    Kind kind = Kind::Failed;
    std::uint64_t request = 0;
    std::filesystem::path path;
    std::shared_ptr<const CryptomatteFile> file;  // from Opened on
    std::string type;  // the type decoded first
    Box rows;  // Band: the display rows decoded (one or several bands)
    FloatImage preview;  // Band: their preview colours (R, G, B), display window wide
    bool coarse = false;  // Band: the first pass is done, the whole frame is covered
    int bands_done = 0;  // of FrameLoader::band_rows() rows each
    int bands_total = 0;  // 0 when the file loads in one go
    std::shared_ptr<const Frame> frame;  // Ranks (the chosen type only), Complete
    std::string error;  // Failed
    // Complete: why the frame holds no ranks though the file has a type (half-float ranks
    // whose IDs overflowed): shown with the beauty instead of refusing the file.
    std::string notice;

    // 0..1 for a progress bar: the bands, then the whole frame.
    double progress() const noexcept;
};

// The runs of bands [first, last] in the order they are decoded: 0, 16, 32, ... alone (the
// first pass, coarse_runs(bands) of them), then 8, 24, ... alone, then 1-7, 9-15, ....
std::vector<std::pair<int, int>> band_runs(int bands);
inline int coarse_runs(int bands) noexcept { return (bands + 15) / 16; }

class FrameLoader {
public:
    using Publish = std::function<void(LoadUpdate)>;

    // Files with at least this many data-window pixels load band by band.
    static constexpr long long kProgressivePixels = 2'000'000;
    // Rows per band: a ZIP chunk (16 rows) for every core of the pool, so each band keeps all of
    // them inflating; at least two chunks.
    static int band_rows() noexcept;

    // `publish` runs on the loader's thread; a UI host hands the update to its own thread.
    explicit FrameLoader(Publish publish);
    ~FrameLoader();  // cancels and joins
    FrameLoader(const FrameLoader&) = delete;
    FrameLoader& operator=(const FrameLoader&) = delete;

    // Supersedes any earlier request; returns this one's number (increasing from 1).
    std::uint64_t load(LoadRequest request);
    // Supersedes everything; nothing more is published.
    void cancel();
    std::uint64_t latest() const noexcept { return latest_.load(); }
    // True while a request is queued or running.
    bool busy() const;

private:
    void run();
    void load_one(std::uint64_t id, const LoadRequest& request);
    // Opened then Complete with the image channels alone and `notice` saying why.
    void complete_without_ranks(std::uint64_t id, const LoadRequest& request,
                                std::shared_ptr<const CryptomatteFile> file, const std::string& notice);
    // Publishes when `update` still belongs to the latest request; false otherwise.
    bool publish(LoadUpdate update);
    bool current(std::uint64_t id) const noexcept { return latest_.load() == id; }

    Publish publish_;
    std::mutex publish_mutex_;  // orders publishing against supersession
    JobQueue<LoadRequest> jobs_;
    std::atomic<std::uint64_t> latest_{0};
    std::thread thread_;
};

}  // namespace cryptomatte::viewer
