// Route Channels: one EXR part, a full-frame channel per name, written from each matte's box, so
// the write costs what the mattes cover (the chunk writer's sparse ZIP).
#include "nodes/decrypt_channels.h"
#include "output/decrypt_routes.h"
#include "output/exr_layouts.h"

namespace cryptomatte::detail {

std::vector<std::string> write_decrypt_channels(const DecryptJob& job) {
    std::vector<std::string> empty;
    const std::vector<FloatImage> mattes = cropped_decrypt_mattes(job, empty);
    write_exr_channels(job.request.output, job.window, job.type.display_window, mattes,
                       decrypt_channel_names(job.request.channels), decrypt_header_metadata(job), job.write,
                       job.threads);
    return {};
}

}  // namespace cryptomatte::detail
