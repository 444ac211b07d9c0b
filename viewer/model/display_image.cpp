#include "model/display_image.h"

#include <cryptomatte/parallel.h>

#include <algorithm>
#include <cmath>
#include <optional>

namespace cryptomatte::viewer {

namespace {

// Rows on core's shared pool; the display conversion is per row and independent.
template <typename Row>
void parallel_rows(int first, int last, Row&& row) {
    parallel_for(first, last + 1, 0, [&](int from, int to) {
        for (int y = from; y < to; ++y) row(y);
    });
}

std::uint8_t quantise(float v) noexcept {
    if (!(v > 0.0f)) return 0;  // also NaN
    if (v >= 1.0f) return 255;
    return static_cast<std::uint8_t>(std::lround(v * 255.0f));
}

std::uint32_t pack(const float* rgb) noexcept {
    return 0xff000000u | (std::uint32_t{quantise(rgb[0])} << 16) | (std::uint32_t{quantise(rgb[1])} << 8) |
           quantise(rgb[2]);
}

struct ChannelMap {
    std::array<std::optional<std::size_t>, 3> rgb;
    // A one-channel image (a matte): grey, and mostly exactly 0 or 1, whose display colours are
    // converted once; only the values between go through the transform per pixel.
    bool grey = false;
    std::uint32_t zero = 0;
    std::uint32_t one = 0;
};

ChannelMap map_channels(const FloatImage& image, const DisplayTransform& transform,
                        const std::array<std::string, 3>& names = kRgb) {
    ChannelMap map;
    if (image.channels.size() == 1) {
        for (auto& c : map.rgb) c = 0;
        map.grey = true;
        float values[6] = {0, 0, 0, 1, 1, 1};
        transform.apply(values, 2);
        map.zero = pack(values);
        map.one = pack(values + 3);
        return map;
    }
    for (int c = 0; c < 3; ++c) map.rgb[c] = image.find_channel(names[static_cast<std::size_t>(c)]);
    return map;
}

// Converts display row y of `image` into `out` (display_window.width() pixels).
void convert_grey_row(const FloatImage& image, const ChannelMap& map, const Box& display,
                      const DisplayTransform& transform, int y, std::uint32_t* out) {
    const auto width = static_cast<std::size_t>(display.width());
    std::fill_n(out, width, map.zero);
    const Box& w = image.window;
    if (w.empty() || y < w.ymin || y > w.ymax) return;
    std::vector<float> between;
    std::vector<std::size_t> at;
    const float* plane = image.plane(0);
    for (int x = std::max(w.xmin, display.xmin), x1 = std::min(w.xmax, display.xmax); x <= x1; ++x) {
        const float v = plane[image.index(x, y)];
        const auto i = static_cast<std::size_t>(x - display.xmin);
        if (v == 0.0f) continue;
        if (v == 1.0f) {
            out[i] = map.one;
            continue;
        }
        between.insert(between.end(), {v, v, v});
        at.push_back(i);
    }
    if (at.empty()) return;
    transform.apply(between.data(), at.size());
    for (std::size_t k = 0; k < at.size(); ++k) out[at[k]] = pack(&between[3 * k]);
}

void convert_row(const FloatImage& image, const ChannelMap& map, const Box& display,
                 const DisplayTransform& transform, int y, std::uint32_t* out) {
    if (map.grey) {
        convert_grey_row(image, map, display, transform, y, out);
        return;
    }
    const auto width = static_cast<std::size_t>(display.width());
    std::vector<float> rgb(3 * width);
    display_row(image, map.rgb, display, transform, y, rgb.data());
    for (std::size_t i = 0; i < width; ++i) out[i] = pack(&rgb[3 * i]);
}

}  // namespace

std::vector<std::pair<int, int>> DisplayImage::valid_ranges() const {
    std::vector<std::pair<int, int>> ranges;
    if (empty()) return ranges;
    if (row_valid.empty()) return {{display_window.ymin, display_window.ymax}};
    for (int i = 0; i < height(); ++i) {
        if (!row_valid[static_cast<std::size_t>(i)]) continue;
        const int y = display_window.ymin + i;
        if (!ranges.empty() && ranges.back().second == y - 1)
            ranges.back().second = y;
        else
            ranges.emplace_back(y, y);
    }
    return ranges;
}

DisplayImage to_display(const FloatImage& image, const DisplayTransform& transform,
                        const std::array<std::string, 3>& rgb) {
    DisplayImage out;
    out.display_window = image.display_window;
    if (image.display_window.empty()) return out;
    out.pixels.assign(
        static_cast<std::size_t>(out.width()) * static_cast<std::size_t>(out.height()),
        0xff000000u);
    const ChannelMap map = map_channels(image, transform, rgb);
    const Box& d = image.display_window;
    parallel_rows(d.ymin, d.ymax, [&](int y) {
        convert_row(image, map, d, transform, y,
                    out.pixels.data() +
                        static_cast<std::size_t>(y - d.ymin) * static_cast<std::size_t>(d.width()));
    });
    return out;
}

DisplayImage tinted(const DisplayImage& base, const FloatImage& matte) {
    DisplayImage out = base;
    const Box& d = base.display_window;
    const Box common = d.intersect(matte.window);
    if (out.empty() || common.empty() || matte.channels.empty()) return out;
    parallel_rows(common.ymin, common.ymax, [&](int y) {
        std::uint32_t* row = out.pixels.data() + static_cast<std::size_t>(y - d.ymin) *
                                                     static_cast<std::size_t>(d.width());
        for (int x = common.xmin; x <= common.xmax; ++x) {
            const float k = kHighlightTint * std::clamp(matte.at(x, y), 0.0f, 1.0f);
            if (!(k > 0.0f)) continue;
            std::uint32_t& p = row[x - d.xmin];
            const float r = ((p >> 16) & 0xff) / 255.0f, g = ((p >> 8) & 0xff) / 255.0f,
                        b = (p & 0xff) / 255.0f;
            const bool near_yellow = 1.0f - r < kNearYellow && 1.0f - g < kNearYellow && b < kNearYellow;
            // Yellow (1, 1, 0), or on yellow a blue (0, 0.35, 1) as far from it as can be seen.
            const float tr = near_yellow ? 0.0f : 1.0f, tg = near_yellow ? 0.35f : 1.0f, tb = near_yellow ? 1.0f : 0.0f;
            p = (p & 0xff000000u) | (std::uint32_t{quantise(r + (tr - r) * k)} << 16) |
                (std::uint32_t{quantise(g + (tg - g) * k)} << 8) | quantise(b + (tb - b) * k);
        }
    });
    return out;
}

DisplayImage outlined(const DisplayImage& base, const FloatImage& matte) {
    DisplayImage out = base;
    const Box& d = base.display_window;
    if (out.empty() || matte.channels.empty()) return out;
    const auto inside = [&](int x, int y) {
        return matte.window.contains(x, y) && matte.at(x, y) >= 0.5f;
    };
    parallel_rows(d.ymin, d.ymax, [&](int y) {
        std::uint32_t* row = out.pixels.data() + static_cast<std::size_t>(y - d.ymin) * static_cast<std::size_t>(d.width());
        for (int x = d.xmin; x <= d.xmax; ++x) {
            const bool in = inside(x, y);
            const bool edge = (x > d.xmin && inside(x - 1, y) != in) || (x < d.xmax && inside(x + 1, y) != in) ||
                              (y > d.ymin && inside(x, y - 1) != in) || (y < d.ymax && inside(x, y + 1) != in);
            if (!edge) continue;
            std::uint32_t& p = row[x - d.xmin];
            const float luminance = 0.2126f * ((p >> 16) & 0xff) + 0.7152f * ((p >> 8) & 0xff) + 0.0722f * (p & 0xff);
            p = luminance > 127.5f ? 0xff000000u : 0xffffffffu;
        }
    });
    return out;
}

DisplayImage blank_display(const Box& display_window) {
    DisplayImage out;
    out.display_window = display_window;
    if (display_window.empty()) return out;
    out.pixels.assign(
        static_cast<std::size_t>(out.width()) * static_cast<std::size_t>(out.height()),
        0xff000000u);
    out.row_valid.assign(static_cast<std::size_t>(out.height()), 0);
    return out;
}

void mark_rows_valid(DisplayImage& target, int first, int last) {
    if (target.row_valid.empty()) return;
    first = std::max(first, target.display_window.ymin);
    last = std::min(last, target.display_window.ymax);
    for (int y = first; y <= last; ++y)
        target.row_valid[static_cast<std::size_t>(y - target.display_window.ymin)] = 1;
    if (std::all_of(target.row_valid.begin(), target.row_valid.end(),
                    [](auto v) { return v != 0; }))
        target.row_valid.clear();
}

void paste_rows(DisplayImage& target, const FloatImage& band, const DisplayTransform& transform) {
    if (target.empty() || band.window.empty()) return;
    const Box& d = target.display_window;
    const ChannelMap map = map_channels(band, transform);
    const int first = std::max(band.window.ymin, d.ymin), last = std::min(band.window.ymax, d.ymax);
    parallel_rows(first, last, [&](int y) {
        convert_row(band, map, d, transform, y,
                    target.pixels.data() +
                        static_cast<std::size_t>(y - d.ymin) * static_cast<std::size_t>(d.width()));
    });
    mark_rows_valid(target, first, last);
}

}  // namespace cryptomatte::viewer
