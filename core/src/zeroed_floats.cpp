#include <cryptomatte/zeroed_floats.h>

#include "huge_pages.h"

#include <cstring>
#include <new>

namespace cryptomatte {

ZeroedFloats::ZeroedFloats(std::size_t count) : size_(count) {
    if (count == 0) return;
    data_.reset(static_cast<float*>(std::calloc(count, sizeof(float))));
    if (!data_) throw std::bad_alloc();
    detail::advise_huge_pages(data_.get(), count * sizeof(float));
}

ZeroedFloats::ZeroedFloats(const ZeroedFloats& other) : ZeroedFloats(other.size_) {
    if (size_) std::memcpy(data_.get(), other.data_.get(), size_ * sizeof(float));
}

ZeroedFloats& ZeroedFloats::operator=(const ZeroedFloats& other) {
    if (this != &other) *this = ZeroedFloats(other);
    return *this;
}

}  // namespace cryptomatte
