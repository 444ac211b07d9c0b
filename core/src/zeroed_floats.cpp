#include "zeroed_floats.h"

#include "huge_pages.h"

#include <cstdlib>
#include <new>

namespace cryptomatte::detail {

void FreeFloats::operator()(float* p) const noexcept { std::free(p); }

ZeroedFloats zeroed_floats(std::size_t count) {
    if (count == 0) return {};
    ZeroedFloats data(static_cast<float*>(std::calloc(count, sizeof(float))));
    if (!data) throw std::bad_alloc();
    advise_huge_pages(data.get(), count * sizeof(float));
    return data;
}

}  // namespace cryptomatte::detail
