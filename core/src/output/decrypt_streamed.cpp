// Route Streamed: the Channels layout with its rows streamed band by band through OpenEXR's
// writer, for names spread over the frame whose boxes would hold more than the budget.
#include "nodes/decrypt_channels.h"
#include "output/decrypt_routes.h"
#include "output/exr_layouts.h"

namespace cryptomatte::detail {

std::vector<std::string> write_decrypt_streamed(const DecryptJob& job) {
    const std::vector<std::string> names = decrypt_channel_names(job.request.channels);
    ExrStreamWriter writer(job.request.output, job.window, job.type.display_window, names,
                           decrypt_header_metadata(job), job.write, job.threads);
    stream_mattes(job.file, job.type, job.sets, job.request.matte, names,
                  [&](const FloatImage& band) { writer.write(band); }, job.window, job.threads);
    writer.commit();
    return {};
}

}  // namespace cryptomatte::detail
