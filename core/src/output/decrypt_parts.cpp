// Route Parts: one EXR part per name, cropped to its matte's box; the first part carries the
// metadata naming every channel.
#include "nodes/decrypt_channels.h"
#include "output/decrypt_routes.h"
#include "output/exr_layouts.h"

namespace cryptomatte::detail {

std::vector<std::string> write_decrypt_parts(const DecryptJob& job) {
    std::vector<std::string> empty;
    std::vector<FloatImage> mattes = cropped_decrypt_mattes(job, empty);
    record_decrypt_metadata(mattes.front(), job.type.name(), job.request.channels);
    write_exr_parts(job.request.output, mattes, decrypt_channel_names(job.request.channels), job.write, job.threads);
    return empty;
}

}  // namespace cryptomatte::detail
