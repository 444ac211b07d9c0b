#include <cryptomatte/extract.h>

#include "output/decrypt_routes.h"
#include "output/protected_outputs.h"

#include <algorithm>
#include <string>

namespace cryptomatte {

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

std::vector<std::string> write_decrypt(const CryptomatteFile& file, const CryptomatteType& type,
                                       const DecryptRequest& request, int threads) {
    const detail::DecryptJob job = detail::plan_decrypt(file, type, request, threads);
    switch (job.route) {
    case detail::DecryptRoute::OneImage: return detail::write_decrypt_one_image(job);
    case detail::DecryptRoute::Channels: return detail::write_decrypt_channels(job);
    case detail::DecryptRoute::Streamed: return detail::write_decrypt_streamed(job);
    case detail::DecryptRoute::Parts: return detail::write_decrypt_parts(job);
    case detail::DecryptRoute::Files: return detail::write_decrypt_files(job);
    }
    return {};
}

}  // namespace cryptomatte
