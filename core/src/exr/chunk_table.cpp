#include "exr/chunk_table.h"

#include <openexr.h>

namespace cryptomatte::detail {

std::vector<IncompletePart> incomplete_parts(const CoreReadContext& file) {
    std::vector<IncompletePart> out;
    const exr_const_context_t context = file.get();
    int parts = 0;
    exr_get_count(context, &parts);
    for (int p = 0; p < parts; ++p) {
        exr_storage_t storage{};
        int32_t chunks = 0;
        if (exr_get_storage(context, p, &storage) != EXR_ERR_SUCCESS ||
            exr_get_chunk_count(context, p, &chunks) != EXR_ERR_SUCCESS || chunks <= 0)
            continue;
        int missing = 0;
        exr_chunk_info_t info{};
        if (storage == EXR_STORAGE_SCANLINE) {
            exr_attr_box2i_t window{};
            int32_t lines = 0;
            if (exr_get_data_window(context, p, &window) != EXR_ERR_SUCCESS ||
                exr_get_scanlines_per_chunk(context, p, &lines) != EXR_ERR_SUCCESS || lines <= 0)
                continue;
            for (int64_t y = window.min.y; y <= window.max.y; y += lines)
                if (exr_read_scanline_chunk_info(context, p, static_cast<int>(y), &info) != EXR_ERR_SUCCESS) ++missing;
        } else if (storage == EXR_STORAGE_TILED) {
            // The full-resolution level: the one readers use; lower mip levels are not checked.
            int32_t tile_w = 0, tile_h = 0, level_w = 0, level_h = 0;
            if (exr_get_tile_sizes(context, p, 0, 0, &tile_w, &tile_h) != EXR_ERR_SUCCESS ||
                exr_get_level_sizes(context, p, 0, 0, &level_w, &level_h) != EXR_ERR_SUCCESS || tile_w <= 0 ||
                tile_h <= 0)
                continue;
            for (int ty = 0; ty < (level_h + tile_h - 1) / tile_h; ++ty)
                for (int tx = 0; tx < (level_w + tile_w - 1) / tile_w; ++tx)
                    if (exr_read_tile_chunk_info(context, p, tx, ty, 0, 0, &info) != EXR_ERR_SUCCESS) ++missing;
        }
        if (missing > 0) out.push_back({p, missing, chunks});
    }
    return out;
}

}  // namespace cryptomatte::detail
