#include "model/frame_loader.h"

#include <cryptomatte/error.h>
#include <cryptomatte/parallel.h>
#include <cryptomatte/nodes/preview_node.h>
#include <cryptomatte/rank_image.h>

#include <algorithm>
#include <cctype>
#include <memory>

namespace cryptomatte::viewer {

double LoadUpdate::progress() const noexcept {
    switch (kind) {
        case Kind::Opened: return 0.02;
        case Kind::Band:
            // The bands are about half of a progressive load; load_frame the rest.
            return bands_total ? 0.02 + 0.48 * bands_done / bands_total : 0.02;
        case Kind::Ranks: return 0.5;
        case Kind::Complete:
        case Kind::Failed: return 1.0;
    }
    return 0.0;
}

std::vector<std::pair<int, int>> band_runs(int bands) {
    std::vector<std::pair<int, int>> runs;
    for (int i = 0; i < bands; i += 16) runs.emplace_back(i, i);
    for (int i = 8; i < bands; i += 16) runs.emplace_back(i, i);
    for (int i = 0; i + 1 < bands; i += 8) runs.emplace_back(i + 1, std::min(bands - 1, i + 7));
    return runs;
}

int FrameLoader::band_rows() noexcept { return 16 * std::max(2, thread_count(0)); }

FrameLoader::FrameLoader(Publish publish)
    : publish_(std::move(publish)), thread_([this] { run(); }) {}

FrameLoader::~FrameLoader() {
    jobs_.stop();
    cancel();
    thread_.join();
}

std::uint64_t FrameLoader::load(LoadRequest request) {
    std::uint64_t id = 0;
    {
        // Under the publish lock: once this returns, no older update can be published.
        std::lock_guard publishing(publish_mutex_);
        id = latest_.load() + 1;
        latest_.store(id);
    }
    jobs_.push(id, std::move(request));
    return id;
}

void FrameLoader::cancel() {
    std::lock_guard publishing(publish_mutex_);
    latest_.store(latest_.load() + 1);
}

bool FrameLoader::busy() const { return jobs_.busy(); }

bool FrameLoader::publish(LoadUpdate update) {
    std::lock_guard publishing(publish_mutex_);
    if (!current(update.request)) return false;
    if (update.kind == LoadUpdate::Kind::Complete || update.kind == LoadUpdate::Kind::Failed) jobs_.idle();
    publish_(std::move(update));
    return true;
}

void FrameLoader::run() {
    while (std::optional<JobQueue<LoadRequest>::Job> next = jobs_.pop()) {
        const auto& job = *next;
        if (!current(job.first)) continue;
        try {
            load_one(job.first, job.second);
        } catch (const std::exception& e) {
            // cryptomatte::Error's what() is already "FILE: TYPE: reason".
            LoadUpdate failed;
            failed.kind = LoadUpdate::Kind::Failed;
            failed.request = job.first;
            failed.path = job.second.path;
            failed.error = e.what();
            if (dynamic_cast<const Error*>(&e) == nullptr &&
                failed.error.find(job.second.path.string()) == std::string::npos)
                failed.error = job.second.path.string() + ": " + failed.error;
            publish(std::move(failed));
        }
    }
}

const CryptomatteType* choose_type(const CryptomatteFile& file, const std::string& preferred) {
    for (const CryptomatteType& t : file.types())
        if (t.usable() && t.name() == preferred) return &t;
    const auto is_object = [](const CryptomatteType& t) {
        std::string name = t.name();
        for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        return name.find("object") != std::string::npos;
    };
    const bool any_object = std::any_of(file.types().begin(), file.types().end(),
                                        [&](const CryptomatteType& t) { return t.usable() && is_object(t); });
    const CryptomatteType* chosen = nullptr;
    for (const CryptomatteType& t : file.types()) {
        if (!t.usable() || (any_object && !is_object(t))) continue;
        if (!chosen || t.manifest->size() > chosen->manifest->size()) chosen = &t;
    }
    return chosen;
}

namespace {

bool has_half_ranks(const CryptomatteFile& file) {
    return std::any_of(file.types().begin(), file.types().end(),
                       [](const CryptomatteType& t) { return t.problem_kind == TypeProblem::HalfRanks; });
}

}  // namespace

void FrameLoader::load_one(std::uint64_t id, const LoadRequest& request) {
    auto file = std::make_shared<const CryptomatteFile>(CryptomatteFile::open(request.path));
    const CryptomatteType* chosen = choose_type(*file, request.type);

    // Half-float ranks: decoded anyway when the IDs survived; else the beauty, saying why.
    std::string lost_ids;
    if (!chosen && has_half_ranks(*file)) {
        OpenOptions half;
        half.allow_half_ranks = true;
        auto reopened = std::make_shared<const CryptomatteFile>(CryptomatteFile::open(request.path, half));
        if (const CryptomatteType* type = choose_type(*reopened, request.type)) {
            try {
                check_half_ids(*reopened, *type);
                file = std::move(reopened);
                chosen = type;
            } catch (const Error& e) {
                lost_ids = e.what();
            }
        }
    }
    if (!lost_ids.empty()) {
        complete_without_ranks(id, request, file, lost_ids);
        return;
    }

    // A file whose every type is unusable fails with the first one's problem.
    if (!chosen) file->type(file->types().empty() ? std::string() : file->types().front().name());
    if (!chosen) throw Error(request.path.string(), {}, "no usable Cryptomatte type");

    const Box data = chosen->data_window;
    const long long pixels = data.empty() ? 0 : 1LL * data.width() * data.height();
    const bool progressive =
        request.progressive == LoadRequest::Progressive::Always ||
        (request.progressive == LoadRequest::Progressive::Auto && pixels >= kProgressivePixels);
    const int bands =
        progressive && !data.empty() ? (data.height() + band_rows() - 1) / band_rows() : 0;

    LoadUpdate opened;
    opened.kind = LoadUpdate::Kind::Opened;
    opened.request = id;
    opened.path = request.path;
    opened.file = file;
    opened.type = chosen->name();
    opened.bands_total = bands;
    if (!publish(opened)) return;

    FrameLoadOptions whole;  // the complete frame, at the end
    if (request.scope == LoadRequest::Scope::Shown) {
        whole.types = {chosen->name()};
        whole.image_channels = request.image_channels;
    }
    if (bands > 0) {
        const auto runs = band_runs(bands);
        const auto first_pass = static_cast<std::size_t>(coarse_runs(bands));
        // Every band decoded in place into the one RankImage the frame then holds.
        RankImageReader reader(*file, *chosen, 0);
        const Box display = chosen->display_window;
        int done = 0;
        for (std::size_t k = 0; k < runs.size(); ++k) {
            if (!current(id)) return;
            const int y0 = data.ymin + runs[k].first * band_rows();
            const int y1 = std::min(data.ymax, data.ymin + (runs[k].second + 1) * band_rows() - 1);
            const Box rows{display.xmin, y0, display.xmax, y1};
            reader.read(y0, y1);
            done += runs[k].second - runs[k].first + 1;

            LoadUpdate update = opened;
            update.kind = LoadUpdate::Kind::Band;
            update.rows = rows;
            update.preview = compute_preview(reader.image(), PreviewMode::Colors, nullptr, rows, 0);
            update.coarse = k + 1 == first_pass;
            update.bands_done = done;
            if (!publish(std::move(update))) return;
        }
        if (!current(id)) return;
        RankImage ranks = reader.release();
        auto frame = std::make_shared<Frame>();
        frame->image.display_window = chosen->display_window;
        frame->cryptomattes.push_back(
            {chosen->name(), std::make_shared<const RankImage>(std::move(ranks)), chosen->manifest});
        whole.decoded.push_back(frame->cryptomattes.front());  // decoded once: the whole frame shares it
        LoadUpdate update = opened;
        update.kind = LoadUpdate::Kind::Ranks;
        update.bands_done = bands;
        update.frame = std::move(frame);
        if (!publish(std::move(update))) return;
    }

    if (!current(id)) return;
    auto frame = std::make_shared<const Frame>(load_frame(*file, whole));
    LoadUpdate complete = opened;
    complete.kind = LoadUpdate::Kind::Complete;
    complete.bands_done = bands;
    complete.frame = std::move(frame);
    publish(std::move(complete));
}

void FrameLoader::complete_without_ranks(std::uint64_t id, const LoadRequest& request,
                                         std::shared_ptr<const CryptomatteFile> file, const std::string& notice) {
    LoadUpdate opened;
    opened.kind = LoadUpdate::Kind::Opened;
    opened.request = id;
    opened.path = request.path;
    opened.file = std::move(file);
    if (!publish(opened)) return;
    // No type is usable without half ranks allowed: load_frame reads the image channels alone.
    FrameLoadOptions image_only;
    image_only.image_channels = true;
    LoadUpdate complete = opened;
    complete.kind = LoadUpdate::Kind::Complete;
    complete.frame = std::make_shared<const Frame>(load_frame(*opened.file, image_only));
    complete.notice = notice;
    publish(std::move(complete));
}

}  // namespace cryptomatte::viewer
