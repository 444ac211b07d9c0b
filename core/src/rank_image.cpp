#include <cryptomatte/file.h>
#include <cryptomatte/parallel.h>
#include <cryptomatte/rank_image.h>

#include "exr/exr_access.h"
#include "exr/rank_reader.h"
#include "type_name.h"
#include "zeroed_floats.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

namespace cryptomatte {

RankImage::RankImage(Box window, Box display_window, std::size_t rank_count)
    : window_(window), display_window_(display_window), rank_count_(rank_count),
      planes_(detail::zeroed_floats(2 * rank_count * plane_size())) {}

RankImage::RankImage(const RankImage& other)
    : RankImage(other.window_, other.display_window_, other.rank_count_) {
    std::copy(other.planes().begin(), other.planes().end(), planes().begin());
}

RankImage& RankImage::operator=(const RankImage& other) {
    if (this != &other) *this = RankImage(other);
    return *this;
}

RankImage::RankImage(RankImage&& other) noexcept
    : window_(std::exchange(other.window_, Box{})), display_window_(std::exchange(other.display_window_, Box{})),
      rank_count_(std::exchange(other.rank_count_, 0)), planes_(std::move(other.planes_)) {}

RankImage& RankImage::operator=(RankImage&& other) noexcept {
    window_ = std::exchange(other.window_, Box{});
    display_window_ = std::exchange(other.display_window_, Box{});
    rank_count_ = std::exchange(other.rank_count_, 0);
    planes_ = std::move(other.planes_);
    return *this;
}

RankImage RankImage::cropped(const Box& region) const {
    RankImage out(region, display_window_, rank_count_);
    const Box common = region.intersect(window_);
    if (common.empty()) return out;
    const auto width = static_cast<std::size_t>(common.width());
    for (std::size_t p = 0; p < 2 * rank_count_; ++p)
        for (int y = common.ymin; y <= common.ymax; ++y)
            std::memcpy(out.planes_.get() + p * out.plane_size() + out.index(common.xmin, y),
                        planes_.get() + p * plane_size() + index(common.xmin, y), width * sizeof(float));
    return out;
}

RankImage read_ranks(const CryptomatteFile& file, const CryptomatteType& type,
                     const std::optional<Box>& region, int threads) {
    require_usable(file, type);
    const Box wanted = region.value_or(type.display_window).intersect(type.data_window);
    RankImage image(wanted, type.display_window, type.rank_count());
    if (wanted.empty()) return image;

    detail::RankReader reader(file, type, thread_count(threads));
    if (reader.spans_columns(wanted)) {
        // Whole rows: decoded in place, every chunk in one parallel pass.
        reader.read_into(wanted.ymin, wanted.ymax, image);
        return image;
    }
    const std::size_t width = static_cast<std::size_t>(wanted.width());
    const int column = wanted.xmin - reader.xmin();
    reader.for_each_block(wanted.ymin, wanted.ymax, [&](int y0, int y1) {
        for (int y = y0; y <= y1; ++y)
            for (std::size_t r = 0; r < image.rank_count(); ++r) {
                const std::size_t at = image.index(wanted.xmin, y);
                std::memcpy(image.ids(r) + at, reader.ids(r, y) + column, width * sizeof(float));
                std::memcpy(image.coverages(r) + at, reader.coverages(r, y) + column,
                            width * sizeof(float));
            }
    });
    return image;
}

RankImageReader::RankImageReader(const CryptomatteFile& file, const CryptomatteType& type, int threads)
    : image_((require_usable(file, type), type.data_window), type.display_window, type.rank_count()),
      reader_(std::make_unique<detail::RankReader>(file, type, thread_count(threads))) {}

RankImageReader::~RankImageReader() = default;

void RankImageReader::read(int y0, int y1) {
    y0 = std::max(y0, image_.window().ymin);
    y1 = std::min(y1, image_.window().ymax);
    if (y0 > y1 || image_.window().empty()) return;
    reader_->read_into(y0, y1, image_);
}

}  // namespace cryptomatte

namespace cryptomatte {

void check_half_ids(const CryptomatteFile& file, const CryptomatteType& type, int threads) {
    if (!type.layout.has_half_ranks) return;
    const RankImage ranks = read_ranks(file, type, type.data_window, threads);
    const bool named = type.manifest && !type.manifest->empty();
    bool lost = false, any_known = false, any_covered = false;
    for (std::size_t r = 0; r < ranks.rank_count() && !lost; ++r)
        for (std::size_t i = 0; i < ranks.plane_size(); ++i) {
            if (!(ranks.coverages(r)[i] > 0.0f)) continue;
            const float value = ranks.ids(r)[i];
            const Id id = id_from_float(value);
            if (!std::isfinite(value) || id == 0x80000000u) {
                lost = true;
                break;
            }
            if (id == kBackgroundId) continue;
            any_covered = true;
            any_known = any_known || (named && type.manifest->contains(id));
        }
    if (lost || (named && any_covered && !any_known))
        throw Error(file.path().string(), type.name(),
                    "the IDs overflowed in half floats and cannot be recovered; re-render with 32-bit ranks",
                    "half-ids-lost");
}

}  // namespace cryptomatte
