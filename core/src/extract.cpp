#include <cryptomatte/extract.h>

#include <algorithm>
#include <string>

namespace cryptomatte {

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
                   const std::optional<Box>& region, int threads) {
    const WriteOptions protected_write = protecting_inputs(file, type, write);
    check_output_format(output, "extract", {1});
    check_output_path(output, protected_write);
    FloatImage matte = compute_matte(file, type, ids, options, region, threads);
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

void write_decrypt(const CryptomatteFile& file, const CryptomatteType& type,
                   const std::vector<DecryptChannel>& channels, const std::filesystem::path& output,
                   const MatteOptions& options, const WriteOptions& write, std::string_view what,
                   const std::optional<Box>& region, int threads) {
    // An empty selection would write a file without channels.
    if (channels.empty()) throw Error(file.path().string(), type.name(), "nothing selected");
    const WriteOptions protected_write = protecting_inputs(file, type, write);
    const std::vector<std::filesystem::path> files = decrypt_outputs(output, channels);
    const bool per_channel = is_per_channel_pattern(output);
    const ImageFormat format = check_output_format(output, what, {per_channel ? 1 : channels.size()});
    for (const std::filesystem::path& f : files) check_output_path(f, protected_write);
    const std::string source = file.path().string();

    if (!per_channel && format == ImageFormat::Exr) {
        FloatImage header;  // only its metadata: the pixels are streamed
        header.metadata["cryptomatteMatte/source"] = source;
        record_decrypt_metadata(header, type.name(), channels);
        const Box window = region.value_or(type.display_window);
        ExrStreamWriter writer(output, window, type.display_window, decrypt_channel_names(channels),
                               header.metadata, protected_write, threads);
        stream_decrypt(file, type, channels, options, [&](const FloatImage& band) { writer.write(band); },
                       window, threads);
        writer.commit();
        return;
    }
    FloatImage mattes =
        compute_mattes(file, type, decrypt_id_sets(channels), options, decrypt_channel_names(channels), region, threads);
    if (!per_channel) {
        mattes.metadata["cryptomatteMatte/source"] = source;
        record_decrypt_metadata(mattes, type.name(), channels);
        write_image(output, mattes, protected_write, threads);
        return;
    }
    for (std::size_t c = 0; c < channels.size(); ++c) {
        FloatImage one(mattes.window, mattes.display_window, {"A"});
        std::copy_n(mattes.plane(c), mattes.plane_size(), one.plane(0));
        one.metadata["cryptomatteMatte/source"] = source;
        one.metadata["cryptomatteMatte/layer"] = type.name();
        one.metadata["cryptomatteMatte/name"] = channels[c].name;
        write_image(files[c], one, protected_write, threads);
    }
}

}  // namespace cryptomatte
