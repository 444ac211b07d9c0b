// Route OneImage: a PNG or TIFF of every channel, computed whole (neither format keeps a data
// window to crop to) and written by OpenImageIO.
#include "nodes/decrypt_channels.h"
#include "output/decrypt_routes.h"

namespace cryptomatte::detail {

std::vector<std::string> write_decrypt_one_image(const DecryptJob& job) {
    const std::vector<DecryptChannel>& channels = job.request.channels;
    FloatImage mattes = compute_mattes(job.file, job.type, job.sets, job.request.matte, decrypt_channel_names(channels),
                                       job.request.region, job.threads);
    mattes.metadata["cryptomatteMatte/source"] = job.file.path().string();
    record_decrypt_metadata(mattes, job.type.name(), channels);
    write_image(job.request.output, mattes, job.write, job.threads);
    return {};
}

}  // namespace cryptomatte::detail
