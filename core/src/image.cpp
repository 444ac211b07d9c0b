#include <cryptomatte/image.h>

#include "huge_pages.h"

#include <algorithm>
#include <numeric>

namespace cryptomatte {

Box Box::intersect(const Box& o) const noexcept {
    return Box{std::max(xmin, o.xmin), std::max(ymin, o.ymin), std::min(xmax, o.xmax),
               std::min(ymax, o.ymax)};
}

Box Box::united(const Box& o) const noexcept {
    if (empty()) return o;
    if (o.empty()) return *this;
    return Box{std::min(xmin, o.xmin), std::min(ymin, o.ymin), std::max(xmax, o.xmax), std::max(ymax, o.ymax)};
}

FloatImage::FloatImage(Box window_, Box display_window_, std::vector<std::string> channel_names)
    : window(window_), display_window(display_window_), channels(std::move(channel_names)) {
    detail::assign_zeros(pixels, window.empty() ? 0 : plane_size() * channels.size());
}

double FloatImage::sum(std::size_t c) const noexcept {
    if (window.empty()) return 0.0;
    const float* p = plane(c);
    return std::accumulate(p, p + plane_size(), 0.0);
}

std::optional<std::size_t> FloatImage::find_channel(std::string_view name) const noexcept {
    for (std::size_t c = 0; c < channels.size(); ++c)
        if (channels[c] == name) return c;
    return std::nullopt;
}

float* FloatImage::channel(std::string_view name) {
    if (const auto c = find_channel(name)) return plane(*c);
    channels.emplace_back(name);
    if (pixels.capacity() < pixels.size() + plane_size()) {
        std::vector<float> grown;
        detail::reserve_in_huge_pages(grown, pixels.size() + plane_size());
        grown.assign(pixels.begin(), pixels.end());
        pixels.swap(grown);
    }
    pixels.resize(pixels.size() + plane_size(), 0.0f);
    return plane(channels.size() - 1);
}

FloatImage FloatImage::cropped(const Box& region) const {
    FloatImage out(region, display_window, channels);
    out.metadata = metadata;
    const Box common = region.intersect(window);
    if (common.empty()) return out;
    const auto width = static_cast<std::size_t>(common.width());
    for (std::size_t c = 0; c < channels.size(); ++c)
        for (int y = common.ymin; y <= common.ymax; ++y)
            std::copy_n(plane(c) + index(common.xmin, y), width, out.plane(c) + out.index(common.xmin, y));
    return out;
}

}  // namespace cryptomatte
