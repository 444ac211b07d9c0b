// Float storage that starts as zeros and costs nothing until written: calloc hands large
// blocks over as the kernel's fresh zero pages (asked for in 2 MB huge pages), so a 4K
// frame's ranks are not zero-filled by one thread before the decoder's threads fill them
// (what faulting in small pages costs is measured in docs/performance.md). RankImage's storage.
#pragma once

#include <cryptomatte/rank_image.h>

#include <cstddef>
#include <memory>

namespace cryptomatte::detail {

using ZeroedFloats = std::unique_ptr<float[], FreeFloats>;

// `count` zeros (null for 0); throws std::bad_alloc when there is no memory for them.
ZeroedFloats zeroed_floats(std::size_t count);

}  // namespace cryptomatte::detail
