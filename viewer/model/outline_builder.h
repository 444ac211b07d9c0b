// Building the manifest's outline and a frame's figures in the background: a million names take
// about a second to split into a tree, so the window asks and carries on. The latest request
// wins; an outline is reused while the manifest and separators stay (a sequence's frames), so a
// new frame costs only its figures. Results are published on the builder's thread, in order:
// the outline as soon as it is built, then the frame's figures.
#pragma once

#include "model/job_queue.h"
#include "model/manifest_outline.h"

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>

namespace cryptomatte::viewer {

struct OutlineRequest {
    std::shared_ptr<const Manifest> manifest;
    std::string separators;
    std::shared_ptr<const RankImage> ranks;  // null: the outline alone (the ranks are still loading)
};

struct OutlineUpdate {
    std::uint64_t request = 0;
    std::shared_ptr<const ManifestOutline> outline;
    std::shared_ptr<const OutlineFigures> figures;  // null in the update that brings a new outline
    std::string error;                              // the tree could not be built
};

class OutlineBuilder {
public:
    using Publish = std::function<void(OutlineUpdate)>;
    explicit OutlineBuilder(Publish publish);
    ~OutlineBuilder();  // joins
    OutlineBuilder(const OutlineBuilder&) = delete;
    OutlineBuilder& operator=(const OutlineBuilder&) = delete;

    // Supersedes any earlier request; returns its number (increasing from 1). A request of no
    // manifest lets the last tree go.
    std::uint64_t build(OutlineRequest request);

private:
    void run();
    void run_one(std::uint64_t id, const OutlineRequest& request);
    bool current(std::uint64_t id) const;

    Publish publish_;
    JobQueue<OutlineRequest> jobs_;
    std::uint64_t requested_ = 0;  // on the host's thread
    std::atomic<std::uint64_t> latest_{0};
    std::shared_ptr<const ManifestOutline> last_;  // reused while manifest and separators stay
    std::thread thread_;
};

}  // namespace cryptomatte::viewer
