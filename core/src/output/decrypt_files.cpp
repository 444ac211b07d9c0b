// Route Files: one single-channel file per name (a {name} pattern), several written at once, as
// OpenEXR compresses each on one thread. Only EXR keeps a data window: PNG and TIFF files hold
// the whole region.
#include <cryptomatte/parallel.h>

#include "output/decrypt_routes.h"

namespace cryptomatte::detail {

std::vector<std::string> write_decrypt_files(const DecryptJob& job) {
    std::vector<std::string> empty;
    std::vector<FloatImage> mattes = cropped_decrypt_mattes(job, empty);
    parallel_for(0, static_cast<int>(mattes.size()), job.threads, [&](int from, int to) {
        for (int c = from; c < to; ++c) {
            FloatImage& one = mattes[static_cast<std::size_t>(c)];
            one.channels = {"A"};
            if (job.format != ImageFormat::Exr) one = one.cropped(job.window);
            write_image(job.files[static_cast<std::size_t>(c)], one, job.write, 1);
        }
    }, 1);
    return empty;
}

}  // namespace cryptomatte::detail
