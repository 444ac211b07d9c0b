#include "huge_pages.h"

#include <sys/mman.h>

#include <cstdint>

namespace cryptomatte::detail {

void advise_huge_pages(void* data, std::size_t bytes) noexcept {
#if defined(MADV_HUGEPAGE)
    constexpr std::uintptr_t kHuge = std::uintptr_t(2) << 20;
    const auto begin = reinterpret_cast<std::uintptr_t>(data);
    const std::uintptr_t end = begin + bytes;
    const std::uintptr_t from = (begin + kHuge - 1) & ~(kHuge - 1);
    const std::uintptr_t to = end & ~(kHuge - 1);
    if (to > from) ::madvise(reinterpret_cast<void*>(from), to - from, MADV_HUGEPAGE);
#else
    (void)data;
    (void)bytes;
#endif
}

void reserve_in_huge_pages(std::vector<float>& pixels, std::size_t floats) noexcept { reserve_huge(pixels, floats); }

void assign_zeros(std::vector<float>& pixels, std::size_t floats) {
    if (floats > pixels.capacity()) {
        std::vector<float>().swap(pixels);  // a fresh mapping, not a copy of the old values
        reserve_in_huge_pages(pixels, floats);
    }
    pixels.assign(floats, 0.0f);
}

}  // namespace cryptomatte::detail
