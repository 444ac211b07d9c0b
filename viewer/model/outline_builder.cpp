#include "model/outline_builder.h"

#include <cryptomatte/error.h>

namespace cryptomatte::viewer {

OutlineBuilder::OutlineBuilder(Publish publish) : publish_(std::move(publish)), thread_([this] { run(); }) {}

OutlineBuilder::~OutlineBuilder() {
    latest_.store(0);  // nothing in flight is current any more
    jobs_.stop();
    thread_.join();
}

std::uint64_t OutlineBuilder::build(OutlineRequest request) {
    const std::uint64_t id = ++requested_;
    latest_.store(id);
    jobs_.push(id, std::move(request));
    return id;
}

bool OutlineBuilder::current(std::uint64_t id) const { return latest_.load() == id; }

void OutlineBuilder::run() {
    while (std::optional<JobQueue<OutlineRequest>::Job> job = jobs_.pop()) {
        const auto& [id, request] = *job;
        if (!request.manifest) {
            last_.reset();  // asked for nothing: the last tree need not stay in memory
            continue;
        }
        try {
            run_one(id, request);
        } catch (const std::exception& e) {
            // A tree that cannot be built (no memory for a hostile manifest) is said, not fatal.
            OutlineUpdate failed;
            failed.request = id;
            failed.error = e.what();
            if (current(id)) publish_(std::move(failed));
        }
    }
}

void OutlineBuilder::run_one(std::uint64_t id, const OutlineRequest& request) {
    std::shared_ptr<const ManifestOutline> outline = last_;
    if (!outline || !same_names(*outline->manifest(), *request.manifest) || outline->separators() != request.separators) {
        outline = std::make_shared<const ManifestOutline>(request.manifest, request.separators);
        last_ = outline;
        OutlineUpdate update;
        update.request = id;
        update.outline = outline;
        if (!current(id)) return;
        publish_(std::move(update));
    }
    if (!request.ranks) return;
    OutlineUpdate update;
    update.request = id;
    update.outline = outline;
    update.figures = std::make_shared<const OutlineFigures>(outline_figures(outline, *request.ranks));
    if (current(id)) publish_(std::move(update));
}

}  // namespace cryptomatte::viewer
