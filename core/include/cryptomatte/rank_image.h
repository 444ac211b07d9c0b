// The ranks of one Cryptomatte type held in memory: for hosts that key the same pixels
// many times (a viewer, a node graph), for encoders (the renderer, Encryptomatte), and
// for writing. Planar: ID of rank r in plane 2r, its coverage in plane 2r + 1.
#pragma once

#include <cryptomatte/id.h>
#include <cryptomatte/image.h>

#include <cstddef>
#include <memory>
#include <optional>
#include <span>
#include <vector>

namespace cryptomatte {

class CryptomatteFile;
struct CryptomatteType;

namespace detail {
struct FreeFloats {
    void operator()(float* p) const noexcept;
};
}  // namespace detail

class RankImage {
public:
    RankImage() = default;
    // Every rank starts as ID 0 with coverage 0. Throws std::bad_alloc when there is no memory
    // for them.
    RankImage(Box window, Box display_window, std::size_t rank_count);
    RankImage(const RankImage& other);
    RankImage& operator=(const RankImage& other);
    // A moved-from image is empty: no window, no ranks.
    RankImage(RankImage&& other) noexcept;
    RankImage& operator=(RankImage&& other) noexcept;
    ~RankImage() = default;

    const Box& window() const noexcept { return window_; }  // pixels held, display coordinates
    const Box& display_window() const noexcept { return display_window_; }
    std::size_t rank_count() const noexcept { return rank_count_; }

    std::size_t plane_size() const noexcept {
        return window_.empty() ? 0
                               : static_cast<std::size_t>(window_.width()) *
                                     static_cast<std::size_t>(window_.height());
    }
    float* ids(std::size_t r) noexcept { return planes_.get() + 2 * r * plane_size(); }
    const float* ids(std::size_t r) const noexcept { return planes_.get() + 2 * r * plane_size(); }
    float* coverages(std::size_t r) noexcept { return planes_.get() + (2 * r + 1) * plane_size(); }
    const float* coverages(std::size_t r) const noexcept { return planes_.get() + (2 * r + 1) * plane_size(); }
    // Every plane, 2 * rank_count() of plane_size() floats: for bulk copies and for bindings that
    // share the memory (Python's arrays).
    std::span<float> planes() noexcept { return {planes_.get(), 2 * rank_count_ * plane_size()}; }
    std::span<const float> planes() const noexcept { return {planes_.get(), 2 * rank_count_ * plane_size()}; }
    // Index of (x, y), display coordinates inside `window()`, within a plane.
    std::size_t index(int x, int y) const noexcept {
        return static_cast<std::size_t>(y - window_.ymin) * static_cast<std::size_t>(window_.width()) +
               static_cast<std::size_t>(x - window_.xmin);
    }
    // The same ranks over `region`: pixels outside `window()` hold ID 0, coverage 0.
    RankImage cropped(const Box& region) const;

    Id id_at(int x, int y, std::size_t r) const noexcept { return id_from_float(ids(r)[index(x, y)]); }
    float coverage_at(int x, int y, std::size_t r) const noexcept { return coverages(r)[index(x, y)]; }

private:
    Box window_;
    Box display_window_;
    std::size_t rank_count_ = 0;
    // Zeros that cost nothing until written (core/src/zeroed_floats.h): a 4K frame's ranks are
    // not zero-filled by one thread before the decoder's threads fill them.
    std::unique_ptr<float[], detail::FreeFloats> planes_;
};

// Decodes the rank channels of `type` over `region` (default the display window), clipped to
// the data window: only pixels the file holds are kept. Pass the data window for all of them,
// overscan included.
RankImage read_ranks(const CryptomatteFile& file, const CryptomatteType& type,
                     const std::optional<Box>& region = std::nullopt, int threads = 0);

// For a type whose ranks are half floats (decoded with allow_half_ranks): throws Error(file,
// type, "the IDs overflowed in half floats and cannot be recovered; re-render with 32-bit
// ranks") when they are lost, as they nearly always are (a hash's exponent rarely fits a
// half's): a covered sample's ID is infinite, NaN or -0, or the manifest has names and no
// covered sample holds one of them. Does nothing for float ranks.
void check_half_ids(const CryptomatteFile& file, const CryptomatteType& type, int threads = 0);

namespace detail {
class RankReader;
}

// The same ranks over the whole data window, decoded a few rows at a time into one RankImage
// (no copies): for hosts that show rows as they arrive, as the viewer's progressive load does.
// `file` and `type` must outlive it.
class RankImageReader {
public:
    RankImageReader(const CryptomatteFile& file, const CryptomatteType& type, int threads = 0);
    ~RankImageReader();
    RankImageReader(const RankImageReader&) = delete;
    RankImageReader& operator=(const RankImageReader&) = delete;

    // Decodes rows [y0, y1], display coordinates, clipped to the data window; rows not read
    // yet hold ID 0, coverage 0.
    void read(int y0, int y1);
    const RankImage& image() const noexcept { return image_; }
    // The image, moved out: the reader is done.
    RankImage release() noexcept { return std::move(image_); }

private:
    RankImage image_;
    std::unique_ptr<detail::RankReader> reader_;
};

}  // namespace cryptomatte
