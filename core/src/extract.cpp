#include <cryptomatte/extract.h>
#include <cryptomatte/parallel.h>

#include "accelerator_log.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <string>

namespace cryptomatte {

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

}  // namespace

WriteOptions protecting_inputs(const CryptomatteFile& file, const CryptomatteType& type, WriteOptions write) {
    write.inputs.push_back(file.path());
    if (type.manifest_source == ManifestSource::Sidecar) write.inputs.push_back(type.sidecar_path);
    return write;
}

std::filesystem::path output_for_stem(const std::filesystem::path& pattern, const std::string& stem) {
    std::string text = pattern.string();
    for (auto at = text.find(kDecryptNameToken); at != std::string::npos; at = text.find(kDecryptNameToken))
        text.replace(at, kDecryptNameToken.size(), stem);
    return text;
}

void extract_matte(const CryptomatteFile& file, const CryptomatteType& type, const IdSet& ids,
                   std::string_view selection, const std::filesystem::path& output,
                   const MatteOptions& options, const WriteOptions& write,
                   const std::optional<Box>& region, int threads, const BeforeWriting& before_writing) {
    const WriteOptions protected_write = protecting_inputs(file, type, write);
    check_output_format(output, "extract", {1});
    check_output_path(output, protected_write);
    FloatImage matte = compute_matte(file, type, ids, options, region, threads);
    if (before_writing) {
        Warnings warnings;
        if (!ids.empty() && std::all_of(matte.pixels.begin(), matte.pixels.end(), [](float v) { return v == 0.0f; }))
            warnings.push_back({file.path().string(), type.name(), "no pixel holds any selected ID; the matte is 0 everywhere",
                                "no-ids-selected"});
        before_writing(warnings);
    }
    matte.metadata["cryptomatteMatte/source"] = file.path().string();
    matte.metadata["cryptomatteMatte/layer"] = type.name();
    matte.metadata["cryptomatteMatte/selection"] = std::string(selection);
    write_image(output, matte, protected_write, threads);
}

bool is_per_channel_pattern(const std::filesystem::path& output) {
    return output.string().find(kDecryptNameToken) != std::string::npos;
}

std::vector<std::filesystem::path> decrypt_outputs(const std::filesystem::path& output,
                                                   const std::vector<DecryptChannel>& channels) {
    if (!is_per_channel_pattern(output)) return {output};
    std::vector<std::filesystem::path> files;
    for (const DecryptChannel& c : channels) files.push_back(output_for_stem(output, c.stem));
    return files;
}

void stream_decrypt(const CryptomatteFile& file, const CryptomatteType& type,
                    const std::vector<DecryptChannel>& channels, const MatteOptions& options,
                    const std::function<void(const FloatImage& band)>& sink,
                    const std::optional<Box>& region, int threads) {
    stream_mattes(file, type, decrypt_id_sets(channels), options, decrypt_channel_names(channels), sink, region, threads);
}

std::vector<std::string> write_decrypt(const CryptomatteFile& file, const CryptomatteType& type,
                                       const std::vector<DecryptChannel>& channels,
                                       const std::filesystem::path& output, const MatteOptions& options,
                                       const WriteOptions& write, DecryptLayout layout, std::string_view what,
                                       const std::optional<Box>& region, int threads) {
    // An empty selection would write a file without channels.
    if (channels.empty()) throw Error(file.path().string(), type.name(), "nothing selected");
    const WriteOptions protected_write = protecting_inputs(file, type, write);
    const std::vector<std::filesystem::path> files = decrypt_outputs(output, channels);
    const bool per_channel = is_per_channel_pattern(output);
    const ImageFormat format = check_output_format(output, what, {per_channel ? 1 : channels.size()});
    if (layout == DecryptLayout::Parts && (per_channel || format != ImageFormat::Exr))
        throw Error(output.string(), {},
                    per_channel ? "the parts layout writes one file; a {name} pattern writes one file per name"
                                : "the parts layout is EXR only; use .exr");
    for (const std::filesystem::path& f : files) check_output_path(f, protected_write);
    if (format == ImageFormat::Exr)
        for (const DecryptChannel& c : channels) {
            check_exr_name(output, c.channel, layout == DecryptLayout::Parts ? "part" : "channel");
            if (!per_channel) check_exr_name(output, decrypt_channel_attribute(c.channel), "attribute");
        }
    const std::string source = file.path().string();

    if (!per_channel && format != ImageFormat::Exr) {
        FloatImage mattes = compute_mattes(file, type, decrypt_id_sets(channels), options,
                                           decrypt_channel_names(channels), region, threads);
        mattes.metadata["cryptomatteMatte/source"] = source;
        record_decrypt_metadata(mattes, type.name(), channels);
        write_image(output, mattes, protected_write, threads);
        return {};
    }

    // EXR from each name's box: one part, parts, or one file per name.
    const std::vector<IdSet> sets = decrypt_id_sets(channels);
    const std::vector<Box> boxes = matte_boxes(file, type, sets, region, threads);
    FloatImage header;  // the one-part layout's metadata
    header.metadata["cryptomatteMatte/source"] = source;
    record_decrypt_metadata(header, type.name(), channels);
    const Box window = region.value_or(type.display_window);
    if (!per_channel && layout == DecryptLayout::Channels && held_bytes(boxes) > max_held_box_bytes()) {
        // Names spread over the frame (materials, say): their boxes would hold more than the
        // frame of every channel a band at a time does, so the rows are streamed instead.
        detail::report_accelerator(
            kChunkWriter, output.string(), "boxes-over-budget",
            fmt::format("the mattes' boxes would hold {} MiB, over the {} MiB budget (CRYPTOMATTE_BOX_BUDGET_MB); "
                        "rows are streamed through OpenEXR's writer",
                        held_bytes(boxes) >> 20, max_held_box_bytes() >> 20));
        ExrStreamWriter writer(output, window, type.display_window, decrypt_channel_names(channels),
                               header.metadata, protected_write, threads);
        stream_decrypt(file, type, channels, options, [&](const FloatImage& band) { writer.write(band); },
                       window, threads);
        writer.commit();
        return {};
    }
    std::vector<FloatImage> mattes =
        compute_cropped_mattes(file, type, sets, boxes, options, decrypt_channel_names(channels), region, threads);
    std::vector<std::string> empty;
    for (std::size_t c = 0; c < channels.size(); ++c) {
        if (mattes[c].window.empty()) empty.push_back(channels[c].name);
        mattes[c].metadata["cryptomatteMatte/source"] = source;
        mattes[c].metadata["cryptomatteMatte/layer"] = type.name();
        mattes[c].metadata["cryptomatteMatte/name"] = channels[c].name;
    }
    if (!per_channel && layout == DecryptLayout::Channels) {
        // One part: every name a channel over the whole window, written from the boxes.
        write_exr_channels(output, window, type.display_window, mattes, decrypt_channel_names(channels),
                           header.metadata, protected_write, threads);
        return {};
    }
    if (!per_channel) {
        record_decrypt_metadata(mattes.front(), type.name(), channels);
        std::vector<std::string> part_names;
        for (const DecryptChannel& c : channels) part_names.push_back(c.channel);
        write_exr_parts(output, mattes, part_names, protected_write, threads);
        return empty;
    }
    // One file per name, several at once (OpenEXR compresses each on one thread). Only EXR keeps
    // a data window: PNG and TIFF files hold the whole region.
    parallel_for(0, static_cast<int>(channels.size()), threads, [&](int from, int to) {
        for (int c = from; c < to; ++c) {
            FloatImage& one = mattes[static_cast<std::size_t>(c)];
            one.channels = {"A"};
            if (format != ImageFormat::Exr) one = one.cropped(window);
            write_image(files[static_cast<std::size_t>(c)], one, protected_write, 1);
        }
    }, 1);
    return empty;
}

}  // namespace cryptomatte
