#include "output/decrypt_routes.h"

#include "accelerator_log.h"
#include "nodes/decrypt_channels.h"
#include "output/exr_layouts.h"
#include "output/protected_outputs.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>

namespace cryptomatte::detail {

namespace {

// What the boxes of a decrypt may hold before the channels layout streams its rows instead:
// 2 GiB (64 full frames of 4K), or CRYPTOMATTE_BOX_BUDGET_MB from the environment.
std::size_t max_held_box_bytes() noexcept {
    const char* budget = std::getenv("CRYPTOMATTE_BOX_BUDGET_MB");
    char* end = nullptr;
    const unsigned long long megabytes = budget ? std::strtoull(budget, &end, 10) : 0;
    if (!budget || end == budget || *end != '\0') return std::size_t{2} << 30;
    return static_cast<std::size_t>(std::min<unsigned long long>(megabytes, 1ull << 40)) << 20;
}

std::size_t held_bytes(const std::vector<Box>& boxes) noexcept {
    std::size_t pixels = 0;
    for (const Box& b : boxes)
        if (!b.empty()) pixels += static_cast<std::size_t>(b.width()) * static_cast<std::size_t>(b.height());
    return pixels * sizeof(float);
}

// Refuses, before any work, what the request's output cannot hold.
void check_decrypt_outputs(const DecryptJob& job, bool per_channel) {
    const DecryptRequest& request = job.request;
    if (request.layout == DecryptLayout::Parts && (per_channel || job.format != ImageFormat::Exr))
        throw Error(request.output.string(), {},
                    per_channel ? "the parts layout writes one file; a {name} pattern writes one file per name"
                                : "the parts layout is EXR only; use .exr");
    for (const std::filesystem::path& f : job.files) check_output_path(f, job.write);
    if (job.format != ImageFormat::Exr) return;
    for (const DecryptChannel& c : request.channels) {
        check_exr_name(request.output, c.channel, request.layout == DecryptLayout::Parts ? "part" : "channel");
        if (!per_channel) check_exr_name(request.output, decrypt_channel_attribute(c.channel), "attribute");
    }
}

DecryptRoute choose_route(const DecryptJob& job, bool per_channel) {
    if (per_channel) return DecryptRoute::Files;
    if (job.format != ImageFormat::Exr) return DecryptRoute::OneImage;
    if (job.request.layout == DecryptLayout::Parts) return DecryptRoute::Parts;
    if (held_bytes(job.boxes) <= max_held_box_bytes()) return DecryptRoute::Channels;
    // Names spread over the frame (materials, say): their boxes would hold more than the frame
    // of every channel a band at a time does, so the rows are streamed instead.
    report_accelerator(kChunkWriter, job.request.output.string(), "boxes-over-budget",
                       fmt::format("the mattes' boxes would hold {} MiB, over the {} MiB budget "
                                   "(CRYPTOMATTE_BOX_BUDGET_MB); rows are streamed through OpenEXR's writer",
                                   held_bytes(job.boxes) >> 20, max_held_box_bytes() >> 20));
    return DecryptRoute::Streamed;
}

}  // namespace

DecryptJob plan_decrypt(const CryptomatteFile& file, const CryptomatteType& type, const DecryptRequest& request,
                        int threads) {
    // An empty selection would write a file without channels.
    if (request.channels.empty()) throw Error(file.path().string(), type.name(), "nothing selected");
    const bool per_channel = is_per_channel_pattern(request.output);
    DecryptJob job(file, type, request, threads);
    job.write = protecting_inputs(file, type, request.write);
    job.files = decrypt_outputs(request.output, request.channels);
    job.format = check_output_format(request.output, request.caller, {per_channel ? 1 : request.channels.size()});
    check_decrypt_outputs(job, per_channel);
    job.window = request.region.value_or(type.display_window);
    job.sets = decrypt_id_sets(request.channels);
    if (per_channel || job.format == ImageFormat::Exr)
        job.boxes = matte_boxes(file, type, job.sets, request.region, threads);
    job.route = choose_route(job, per_channel);
    return job;
}

std::vector<FloatImage> cropped_decrypt_mattes(const DecryptJob& job, std::vector<std::string>& empty) {
    const std::vector<DecryptChannel>& channels = job.request.channels;
    std::vector<FloatImage> mattes = compute_cropped_mattes(job.file, job.type, job.sets, job.boxes, job.request.matte,
                                                            decrypt_channel_names(channels), job.request.region,
                                                            job.threads);
    for (std::size_t c = 0; c < channels.size(); ++c) {
        if (mattes[c].window.empty()) empty.push_back(channels[c].name);
        mattes[c].metadata["cryptomatteMatte/source"] = job.file.path().string();
        mattes[c].metadata["cryptomatteMatte/layer"] = job.type.name();
        mattes[c].metadata["cryptomatteMatte/name"] = channels[c].name;
    }
    return mattes;
}

std::map<std::string, std::string> decrypt_header_metadata(const DecryptJob& job) {
    FloatImage header;
    header.metadata["cryptomatteMatte/source"] = job.file.path().string();
    record_decrypt_metadata(header, job.type.name(), job.request.channels);
    return header.metadata;
}

}  // namespace cryptomatte::detail
