#include "model/outline_builder.h"

#include <cryptomatte/error.h>

#include <chrono>

namespace cryptomatte::viewer {

namespace {
double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// A sequence's frames each parse their own manifest, mostly the same names: those keep the tree.
bool same_names(const Manifest& a, const Manifest& b) {
    if (&a == &b) return true;
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (a.entries()[i].id != b.entries()[i].id || a.entries()[i].name != b.entries()[i].name) return false;
    return true;
}
}  // namespace

OutlineBuilder::OutlineBuilder(Publish publish) : publish_(std::move(publish)), thread_([this] { run(); }) {}

OutlineBuilder::~OutlineBuilder() {
    {
        const std::lock_guard lock(mutex_);
        stop_ = true;
        pending_.reset();
    }
    wake_.notify_all();
    thread_.join();
}

std::uint64_t OutlineBuilder::build(OutlineRequest request) {
    std::uint64_t id = 0;
    {
        const std::lock_guard lock(mutex_);
        id = ++latest_;
        pending_.emplace(id, std::move(request));
    }
    wake_.notify_all();
    return id;
}

bool OutlineBuilder::busy() const {
    const std::lock_guard lock(mutex_);
    return running_ || pending_.has_value();
}

bool OutlineBuilder::current(std::uint64_t id) const {
    const std::lock_guard lock(mutex_);
    return !stop_ && latest_ == id;
}

void OutlineBuilder::run() {
    for (;;) {
        std::pair<std::uint64_t, OutlineRequest> job;
        {
            std::unique_lock lock(mutex_);
            running_ = false;
            wake_.wait(lock, [this] { return stop_ || pending_.has_value(); });
            if (stop_) return;
            job = std::move(*pending_);
            pending_.reset();
            running_ = true;
        }
        const auto& [id, request] = job;
        if (!request.manifest) continue;
        std::shared_ptr<const ManifestOutline> outline = last_;
        if (!outline || !same_names(*outline->manifest(), *request.manifest) || outline->separators() != request.separators) {
            const auto start = std::chrono::steady_clock::now();
            OutlineUpdate update;
            update.request = id;
            try {
                outline = std::make_shared<const ManifestOutline>(request.manifest, request.separators);
            } catch (const Error& e) {
                update.error = e.what();
                if (current(id)) publish_(std::move(update));
                continue;
            }
            last_ = outline;
            update.outline = outline;
            update.build_seconds = seconds_since(start);
            if (!current(id)) continue;
            publish_(std::move(update));
        }
        if (!request.ranks) continue;
        const auto start = std::chrono::steady_clock::now();
        OutlineUpdate update;
        update.request = id;
        update.outline = outline;
        update.figures = std::make_shared<const OutlineFigures>(outline_figures(outline, *request.ranks));
        update.build_seconds = seconds_since(start);
        if (current(id)) publish_(std::move(update));
    }
}

}  // namespace cryptomatte::viewer
