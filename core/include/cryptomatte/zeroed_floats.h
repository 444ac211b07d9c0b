// Float storage that starts as zeros and costs nothing until written: calloc hands large
// blocks over as the kernel's fresh zero pages (asked for in 2 MB huge pages), so a 4K
// frame's ranks are not zero-filled by one thread before the decoder's threads fill them
// (what faulting in small pages costs is measured in docs/performance.md).
// A fixed size: made once, copied or moved whole, never resized.
#pragma once

#include <cstddef>
#include <cstdlib>
#include <memory>

namespace cryptomatte {

class ZeroedFloats {
public:
    ZeroedFloats() = default;
    // `count` zeros; throws std::bad_alloc when there is no memory for them.
    explicit ZeroedFloats(std::size_t count);
    ZeroedFloats(const ZeroedFloats& other);
    ZeroedFloats& operator=(const ZeroedFloats& other);
    ZeroedFloats(ZeroedFloats&& other) noexcept = default;
    ZeroedFloats& operator=(ZeroedFloats&& other) noexcept = default;

    float* data() noexcept { return data_.get(); }
    const float* data() const noexcept { return data_.get(); }
    std::size_t size() const noexcept { return size_; }
    bool empty() const noexcept { return size_ == 0; }
    float& operator[](std::size_t i) noexcept { return data_[i]; }
    const float& operator[](std::size_t i) const noexcept { return data_[i]; }
    float* begin() noexcept { return data(); }
    float* end() noexcept { return data() + size_; }
    const float* begin() const noexcept { return data(); }
    const float* end() const noexcept { return data() + size_; }

private:
    struct Free {
        void operator()(float* p) const noexcept { std::free(p); }
    };
    std::unique_ptr<float[], Free> data_;
    std::size_t size_ = 0;
};

}  // namespace cryptomatte
