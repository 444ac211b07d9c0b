#include <cryptomatte/frame.h>
#include <cryptomatte/image_io.h>
#include <cryptomatte/writer.h>

#include "accelerator_log.h"
#include "exr/chunk_decoder.h"
#include "exr/exr_access.h"
#include "exr/part_headers.h"
#include "exr/rank_reader.h"
#include "type_name.h"

#include <fmt/format.h>

#include <algorithm>
#include <memory>
#include <set>

namespace cryptomatte {

namespace {

bool is_cryptomatte_attribute(std::string_view name) {
    return name.starts_with("cryptomatte/") || name.starts_with("exr/cryptomatte/");
}


// The channels that are neither ranks nor previews of a usable type, as Frame::image names
// them, and the parts they are in.
struct ImageChannels {
    std::vector<ChannelRef> channels;
    std::vector<std::string> names;
    std::vector<Box> windows;  // of each one's part
};

ImageChannels plan_image_channels(const CryptomatteFile& file) {
    const detail::FileHeaders& headers = detail::file_headers(file);

    // Rank and preview channels of every usable type stay out of the image; those of a type
    // that cannot be decoded stay in it, as plain channels.
    std::set<std::pair<int, std::string>> taken;
    for (const CryptomatteType& t : file.types()) {
        if (!t.usable()) continue;
        for (const Rank& r : t.layout.ranks) {
            taken.emplace(r.id.part, r.id.name);
            taken.emplace(r.coverage.part, r.coverage.name);
        }
        for (const ChannelRef& c : t.layout.preview) taken.emplace(c.part, c.name);
    }

    ImageChannels plan;
    std::set<std::string> seen;
    for (std::size_t p = 0; p < headers.parts.size(); ++p) {
        const detail::PartHeader& header = headers.parts[p];
        for (const detail::PartChannel& c : header.channels) {
            if (taken.count({static_cast<int>(p), c.name}) || c.x_sampling != 1 || c.y_sampling != 1) continue;
            // The same channel name in two parts: keep both, the later one by part name.
            std::string name = detail::claim_channel_name(seen, header.name, c.name);
            if (name.empty()) continue;
            plan.channels.push_back({static_cast<int>(p), c.name, ChannelType::Float});
            plan.names.push_back(std::move(name));
            plan.windows.push_back(header.data_window);
        }
    }
    return plan;
}

FloatImage read_planned_channels(const CryptomatteFile& file, const ImageChannels& plan, int threads) {
    const detail::FileHeaders& headers = detail::file_headers(file);
    Box window;
    for (const Box& w : plan.windows) window = window.united(w);
    detail::refuse_huge_union(window, file.path().string());
    const detail::PartHeader& first = headers.parts.front();
    FloatImage image(plan.channels.empty() ? Box{} : window, first.display_window, plan.names);
    for (const auto& [name, value] : first.strings)
        if (!is_cryptomatte_attribute(name)) image.metadata[std::string(name)] = std::string(value);
    if (plan.channels.empty()) return image;

    // Core's chunk decoder when the layout is one it reads (renders put the beauty in the chunks
    // of the ranks, so OpenEXR's zlib would inflate every rank again), else OpenEXR's reader,
    // which also rereads whatever a damaged chunk left.
    std::vector<float*> planes;
    for (std::size_t c = 0; c < plan.channels.size(); ++c) planes.push_back(image.plane(c));
    detail::ChunkDecoder::Opened fast = detail::ChunkDecoder::open(file, plan.channels, window, threads);
    detail::report_accelerator(kChunkDecoder, file.path().string(), fast.decline, std::move(fast.detail));
    if (fast.decoder && fast.decoder->read(window.ymin, window.ymax, planes)) return image;
    if (fast.decoder)
        detail::report_accelerator(kChunkDecoder, file.path().string(), "damaged-chunk",
                                   "a chunk of the image's channels did not decode; OpenEXR's reader rereads them");
    auto exr = detail::open_exr(file);
    const int kBlock = 64;
    for (int y0 = window.ymin; y0 <= window.ymax; y0 += kBlock) {
        const int y1 = std::min(window.ymax, y0 + kBlock - 1);
        std::vector<float*> rows;
        for (std::size_t c = 0; c < plan.channels.size(); ++c)
            rows.push_back(image.plane(c) + image.index(window.xmin, y0));
        detail::read_channel_rows(*exr, plan.channels, window, y0, y1, rows, file.path().string(), {});
    }
    return image;
}

}  // namespace

const LoadedType& Frame::cryptomatte(std::string_view name) const {
    const LoadedType* found = nullptr;
    if (name.empty() && cryptomattes.size() == 1 && unloaded.empty()) found = &cryptomattes.front();
    // Loaded and unloaded types are one list of names, so a loose name finds either.
    std::vector<std::string> all;
    for (const LoadedType& type : cryptomattes) all.push_back(type.name);
    for (const UnloadedType& u : unloaded) all.push_back(u.name);
    if (!name.empty())
        if (const auto at = match_type_name(name, all)) {
            if (*at < cryptomattes.size()) return cryptomattes[*at];
            throw Error(source.string(), unloaded[*at - cryptomattes.size()].name,
                        unloaded[*at - cryptomattes.size()].reason);
        }
    if (found) return *found;
    // The only type there is, unloaded: say why it is not here.
    for (const UnloadedType& u : unloaded)
        if (name.empty() && cryptomattes.empty() && unloaded.size() == 1) throw Error(source.string(), u.name, u.reason);
    std::string names;
    for (const LoadedType& type : cryptomattes) names += (names.empty() ? "" : ", ") + type.name;
    for (const UnloadedType& u : unloaded) names += (names.empty() ? "" : ", ") + u.name + " (not loaded)";
    const std::size_t count = cryptomattes.size() + unloaded.size();
    if (count == 0) throw UnknownType(source.string(), std::string(name), "the image holds no Cryptomatte types");
    if (name.empty())
        throw UnknownType(source.string(), {},
                          fmt::format("the image holds {} Cryptomatte types; choose one of: {}", count, names));
    throw no_such_type(source.string(), name, all, names);
}

LoadedType* Frame::find_cryptomatte(std::string_view name) noexcept {
    for (LoadedType& type : cryptomattes)
        if (type.name == name) return &type;
    return nullptr;
}

Box Frame::display_window() const noexcept {
    if (!image.display_window.empty() || cryptomattes.empty()) return image.display_window;
    return cryptomattes.front().ranks->display_window();
}

Frame load_frame(const CryptomatteFile& file, const FrameLoadOptions& options, int threads) {
    Frame frame;
    frame.source = file.path();
    frame.warnings = file.warnings();
    for (const CryptomatteType& t : file.types()) {
        const bool wanted = options.types.empty() ||
                            std::find(options.types.begin(), options.types.end(), t.name()) !=
                                options.types.end();
        if (!wanted) continue;
        if (options.types.empty() && !t.usable()) {
            frame.unloaded.push_back({t.name(), t.problem});
            frame.warnings.push_back({file.path().string(), t.name(), "not loaded: " + t.problem,
                                      "type-not-loaded"});
            continue;
        }
        const CryptomatteType& type = file.type(t.name());  // throws for an unusable type asked for
        frame.warnings.insert(frame.warnings.end(), type.warnings.begin(), type.warnings.end());
        // The manifest is the file's, shared, not copied; the ranks are decoded once (here, or
        // by the host), and shared by every frame made from this one.
        std::shared_ptr<const RankImage> ranks;
        for (const LoadedType& done : options.decoded)
            if (done.name == type.name()) ranks = done.ranks;
        if (!ranks) ranks = std::make_shared<const RankImage>(read_ranks(file, type, type.data_window, threads));
        frame.cryptomattes.push_back({type.name(), std::move(ranks), type.manifest});
    }
    for (const std::string& name : options.types)
        if (!frame.find_cryptomatte(name)) file.type(name);  // names the missing type
    if (options.image_channels) frame.image = read_planned_channels(file, plan_image_channels(file), threads);
    else if (!frame.cryptomattes.empty())
        frame.image.display_window = frame.cryptomattes.front().ranks->display_window();
    return frame;
}

void write_frame(const std::filesystem::path& path, Frame frame, const CryptomatteWriteOptions& given,
                 int threads) {
    // A frame never overwrites the file it was read from, listed or not, as the CLI never does.
    CryptomatteWriteOptions options = given;
    if (!frame.source.empty()) options.inputs.push_back(frame.source);
    if (frame.cryptomattes.empty()) {
        if (frame.image.channels.empty()) throw Error(path.string(), {}, "nothing to write: no channels");
        WriteOptions write;
        write.inputs = options.inputs;
        write_image(path, frame.image, write, threads);
        return;
    }
    // One EXR has one data window: bring the image and every type onto their union.
    const bool with_image = !frame.image.channels.empty();
    Box window = with_image ? frame.image.window : frame.cryptomattes.front().ranks->window();
    for (const LoadedType& type : frame.cryptomattes) {
        window = window.united(type.ranks->window());
    }
    // `frame` is this function's copy: cropping replaces its pointers, never the shared ranks.
    for (LoadedType& type : frame.cryptomattes)
        if (type.ranks->window() != window)
            type.ranks = std::make_shared<const RankImage>(type.ranks->cropped(window));
    if (with_image && frame.image.window != window) frame.image = frame.image.cropped(window);
    write_cryptomatte_exr(path, frame.cryptomattes, with_image ? &frame.image : nullptr, options, threads);
}

std::vector<std::string> image_channel_names(const CryptomatteFile& file) { return plan_image_channels(file).names; }

FloatImage read_image_channels(const CryptomatteFile& file, const std::vector<std::string>& names, int threads) {
    const ImageChannels all = plan_image_channels(file);
    ImageChannels wanted;
    for (const std::string& name : names) {
        const auto at = std::find(all.names.begin(), all.names.end(), name);
        if (at == all.names.end())
            throw Error(file.path().string(), {}, fmt::format("no image channel {}", name));
        const auto i = static_cast<std::size_t>(at - all.names.begin());
        wanted.channels.push_back(all.channels[i]);
        wanted.names.push_back(all.names[i]);
        wanted.windows.push_back(all.windows[i]);
    }
    return read_planned_channels(file, wanted, threads);
}

}  // namespace cryptomatte
