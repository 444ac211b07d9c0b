// Shared by the viewer tests: the bundled sample, its known values, a small synthetic
// sequence whose names change per frame, and loading a model to completion.
#pragma once

#include "model/frame_loader.h"
#include "model/image_model.h"

#include <cryptomatte/id.h>
#include <cryptomatte/writer.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace cryptomatte::viewer::test {

inline const std::filesystem::path kSamples =
    std::filesystem::path(CRYPTOMATTE_SOURCE_DIR) / "samples/psyop";
inline const std::filesystem::path kCornell = kSamples / "cornellBox_CryptoWildcard.0001.exr";
inline const std::filesystem::path kMultichannel = kSamples / "multichannel.exr";
inline const std::filesystem::path kShippedConfig = CRYPTOMATTE_VIEWER_SOURCE_OCIO;

// From docs/conformance.md: Nuke (600,150) and (350,150) on cornellBox frame 1 are
// display rows 389 from the top; per-name matte sums over the image.
inline constexpr int kAsteriskX = 600, kSphereX = 350, kPickY = 389;
inline constexpr double kAsteriskSum = 37868.6224;
inline constexpr double kSphereSum = 12589.8812;
inline constexpr double kSumTolerance = 0.01;
inline const char* const kAsteriskList = R"("has_\*_asterisk")";
inline const char* const kBothList = R"("has_\*_asterisk", "sphere_\?_2")";
inline const char* const kSphereList = R"("sphere_\?_2")";

// Frames 1 and 2 of dir/shot.####.exr, 16x8, one type "CryptoObject" with two names:
// "obj_a<frame>" on the left half and "other" on the right, coverage 1.
inline void write_sequence(const std::filesystem::path& dir) {
    const Box box{0, 0, 15, 7};
    for (int frame : {1, 2}) {
        RankImage ranks(box, box, 2);
        Manifest manifest;
        const std::string left = "obj_a" + std::to_string(frame);
        manifest.add(left, id_from_name(left));
        manifest.add("other", id_from_name("other"));
        for (int y = box.ymin; y <= box.ymax; ++y)
            for (int x = box.xmin; x <= box.xmax; ++x) {
                const std::size_t i = ranks.index(x, y);
                ranks.ids(0)[i] = id_to_float(id_from_name(x < 8 ? left : "other"));
                ranks.coverages(0)[i] = 1.0f;
            }
        char name[32];
        std::snprintf(name, sizeof name, "shot.%04d.exr", frame);
        write_cryptomatte_exr(dir / name, {make_loaded_type("CryptoObject", std::move(ranks), std::move(manifest))});
    }
}

// A Blender multilayer file, 16x8: the beauty in "ViewLayer.Combined.R/G/B/A" (0.5, 0.25, 0.125,
// 1), a second colour layer "ViewLayer.DiffCol.R/G/B" (0.9), and "ViewLayer.CryptoObject" with
// "cube" on the left half and "floor" on the right.
inline void write_blender_multilayer(const std::filesystem::path& path) {
    const Box box{0, 0, 15, 7};
    RankImage ranks(box, box, 2);
    Manifest manifest;
    manifest.add("cube", id_from_name("cube"));
    manifest.add("floor", id_from_name("floor"));
    for (int y = box.ymin; y <= box.ymax; ++y)
        for (int x = box.xmin; x <= box.xmax; ++x) {
            ranks.ids(0)[ranks.index(x, y)] = id_to_float(id_from_name(x < 8 ? "cube" : "floor"));
            ranks.coverages(0)[ranks.index(x, y)] = 1.0f;
        }
    FloatImage beauty(box, box, {"ViewLayer.Combined.R", "ViewLayer.Combined.G", "ViewLayer.Combined.B",
                                 "ViewLayer.Combined.A", "ViewLayer.DiffCol.R", "ViewLayer.DiffCol.G",
                                 "ViewLayer.DiffCol.B"});
    const float values[] = {0.5f, 0.25f, 0.125f, 1.0f, 0.9f, 0.9f, 0.9f};
    for (std::size_t c = 0; c < beauty.channels.size(); ++c)
        std::fill_n(beauty.plane(c), beauty.plane_size(), values[c]);
    CryptomatteWriteOptions options;
    options.suffixes = ChannelSuffixes::LowerLetters;  // Blender 3+
    write_cryptomatte_exr(path, {make_loaded_type("ViewLayer.CryptoObject", std::move(ranks), std::move(manifest))},
                          &beauty, options);
}

// Runs a FrameLoader and applies its updates to `model` on this thread until the load
// completes or fails; returns the kinds in the order they were applied.
class ModelLoader {
public:
    ModelLoader()
        : loader_([this](LoadUpdate u) {
              std::lock_guard lock(mutex_);
              queue_.push_back(std::move(u));
              ready_.notify_all();
          }) {}

    std::vector<LoadUpdate::Kind> load(ImageModel& model, LoadRequest request,
                                       std::chrono::seconds timeout = std::chrono::seconds(120)) {
        model.expect(loader_.load(std::move(request)));
        return drain(model, timeout);
    }

    std::vector<LoadUpdate::Kind> drain(ImageModel& model, std::chrono::seconds timeout) {
        std::vector<LoadUpdate::Kind> kinds;
        const auto deadline = std::chrono::steady_clock::now() + timeout;
        for (;;) {
            std::unique_lock lock(mutex_);
            if (!ready_.wait_until(lock, deadline, [this] { return !queue_.empty(); }))
                return kinds;
            LoadUpdate u = std::move(queue_.front());
            queue_.pop_front();
            lock.unlock();
            if (!model.apply(u)) continue;
            kinds.push_back(u.kind);
            if (u.kind == LoadUpdate::Kind::Complete || u.kind == LoadUpdate::Kind::Failed)
                return kinds;
        }
    }

    // Applies the next update of the expected request; nothing after `timeout`.
    std::optional<LoadUpdate::Kind> next(ImageModel& model, std::chrono::seconds timeout) {
        const auto deadline = std::chrono::steady_clock::now() + timeout;
        for (;;) {
            std::unique_lock lock(mutex_);
            if (!ready_.wait_until(lock, deadline, [this] { return !queue_.empty(); }))
                return std::nullopt;
            LoadUpdate u = std::move(queue_.front());
            queue_.pop_front();
            lock.unlock();
            if (model.apply(u)) return u.kind;
        }
    }

    FrameLoader& loader() { return loader_; }

private:
    std::mutex mutex_;
    std::condition_variable ready_;
    std::deque<LoadUpdate> queue_;
    FrameLoader loader_;  // last: its thread stops before the queue goes
};

}  // namespace cryptomatte::viewer::test
