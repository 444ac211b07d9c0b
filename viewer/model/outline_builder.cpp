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

bool OutlineBuilder::busy() const { return jobs_.busy(); }

bool OutlineBuilder::current(std::uint64_t id) const { return latest_.load() == id; }

void OutlineBuilder::run() {
    while (std::optional<JobQueue<OutlineRequest>::Job> job = jobs_.pop()) {
        const auto& [id, request] = *job;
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
