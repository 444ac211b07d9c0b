#include <cryptomatte/image.h>

#include <algorithm>
#include <numeric>

namespace cryptomatte {

Box Box::intersect(const Box& o) const noexcept {
    return Box{std::max(xmin, o.xmin), std::max(ymin, o.ymin), std::min(xmax, o.xmax),
               std::min(ymax, o.ymax)};
}

FloatImage::FloatImage(Box window_, Box display_window_, std::vector<std::string> channel_names)
    : window(window_), display_window(display_window_), channels(std::move(channel_names)) {
    pixels.assign(window.empty() ? 0 : plane_size() * channels.size(), 0.0f);
}

double FloatImage::sum(std::size_t c) const noexcept {
    if (window.empty()) return 0.0;
    const float* p = plane(c);
    return std::accumulate(p, p + plane_size(), 0.0);
}

}  // namespace cryptomatte
