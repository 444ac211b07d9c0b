// Internal: the one seam between core's hand-written ZIP steps and OpenEXRCore's own.
//
// OpenEXR 3.1 (Debian 12's) inflates and deflates ZIP chunks with zlib, so core does ZIP's
// steps itself with libdeflate: the byte split and predictor, and the deflate and inflate of
// dense chunks (chunk_decoder.cpp: undo_predictor, interleave; chunk_writer.cpp:
// split_and_predict, pack_dense). From OpenEXR 3.2, OpenEXRCore uses libdeflate itself: a
// build against it sends dense ZIP chunks through OpenEXRCore's pipelines, as RLE and PIZ
// always go. The sparse splicing (chunks that are mostly zeros, deflated piecewise) is core's
// own either way: OpenEXR has nothing like it.
#pragma once

#include <OpenEXRConfig.h>

#include <cstdlib>
#include <string_view>

namespace cryptomatte::detail {

inline constexpr bool kOpenExrDeflatesWithLibdeflate =
    OPENEXR_VERSION_MAJOR > 3 || (OPENEXR_VERSION_MAJOR == 3 && OPENEXR_VERSION_MINOR >= 2);

// Whether ZIP's dense steps are core's (true on OpenEXR 3.1). CRYPTOMATTE_ZIP=openexr sends
// them through OpenEXRCore on any version, so the tests run the path a 3.2 build takes.
inline bool hand_written_zip() noexcept {
    const char* choice = std::getenv("CRYPTOMATTE_ZIP");
    if (choice && std::string_view(choice) == "openexr") return false;
    return !kOpenExrDeflatesWithLibdeflate;
}

}  // namespace cryptomatte::detail
