#include <cryptomatte/coco_rle.h>

#include <fmt/format.h>

#include <algorithm>
#include <cstddef>

namespace cryptomatte {

std::uint64_t CocoRle::area() const noexcept {
    std::uint64_t area = 0;
    for (std::size_t i = 1; i < counts.size(); i += 2) area += counts[i];
    return area;
}

std::array<std::uint32_t, 4> CocoRle::bbox() const noexcept {
    if (height <= 0) return {0, 0, 0, 0};
    const auto h = std::uint64_t(height);
    std::uint64_t at = 0;  // column-major index of the run's first pixel
    std::uint64_t x0 = UINT64_MAX, x1 = 0, y0 = UINT64_MAX, y1 = 0;
    for (std::size_t i = 0; i < counts.size(); ++i) {
        const std::uint64_t n = counts[i];
        if (i % 2 == 1 && n > 0) {
            const std::uint64_t last = at + n - 1;
            x0 = std::min(x0, at / h);
            x1 = std::max(x1, last / h);
            if (at / h == last / h) {
                y0 = std::min(y0, at % h);
                y1 = std::max(y1, last % h);
            } else {  // a run over a column's end reaches its bottom row and the next one's top
                y0 = 0;
                y1 = h - 1;
            }
        }
        at += n;
    }
    if (x0 == UINT64_MAX) return {0, 0, 0, 0};
    return {std::uint32_t(x0), std::uint32_t(y0), std::uint32_t(x1 - x0 + 1), std::uint32_t(y1 - y0 + 1)};
}

std::vector<CocoRle> coco_rle_of_labels(const std::uint32_t* labels, int width, int height,
                                        std::uint32_t label_count) {
    std::vector<CocoRle> masks(label_count);
    // Where each label's last run of 1s ends, in column-major order: a label seen there again
    // extends its run, and anywhere else first closes the 0s since.
    std::vector<std::uint64_t> end(label_count, 0);
    for (CocoRle& m : masks) {
        m.width = width;
        m.height = height;
    }
    const auto w = std::size_t(std::max(width, 0));
    const auto h = std::size_t(std::max(height, 0));
    std::uint64_t at = 0;
    for (std::size_t x = 0; x < w; ++x)
        for (std::size_t y = 0; y < h; ++y, ++at) {
            const std::uint32_t k = labels[y * w + x];
            std::vector<std::uint32_t>& counts = masks[k].counts;
            if (end[k] == at && !counts.empty()) {
                ++counts.back();
            } else {
                counts.push_back(std::uint32_t(at - end[k]));  // the 0s before: none for a mask that starts at 0
                counts.push_back(1);
            }
            end[k] = at + 1;
        }
    for (std::uint32_t k = 0; k < label_count; ++k) {
        std::vector<std::uint32_t>& counts = masks[k].counts;
        if (end[k] < at || counts.empty()) counts.push_back(std::uint32_t(at - end[k]));
    }
    return masks;
}

std::string coco_rle_string(const std::vector<std::uint32_t>& counts) {
    std::string text;
    text.reserve(counts.size() * 2);
    for (std::size_t i = 0; i < counts.size(); ++i) {
        std::int64_t x = counts[i];
        if (i > 2) x -= std::int64_t(counts[i - 2]);
        for (bool more = true; more;) {
            int c = int(x & 0x1f);
            x >>= 5;  // arithmetic: a negative difference stays negative
            // The last group is the one whose sign bit (0x10) already says what the rest is.
            more = (c & 0x10) ? x != -1 : x != 0;
            if (more) c |= 0x20;
            text.push_back(char(c + 48));
        }
    }
    return text;
}

std::vector<std::uint32_t> parse_coco_rle_string(std::string_view text, const Location& where) {
    std::vector<std::uint32_t> counts;
    const auto fail = [&](std::size_t position, std::string_view why) {
        throw Error(where.file, where.type,
                    fmt::format("COCO RLE counts: {} at character {} of {}", why, position + 1, text.size()),
                    "bad-rle");
    };
    std::size_t p = 0;
    while (p < text.size()) {
        const std::size_t start = p;
        std::int64_t x = 0;
        int shift = 0;
        for (bool more = true; more; ++p) {
            if (p == text.size()) fail(p - 1, "a count cut off");
            const int c = int(static_cast<unsigned char>(text[p])) - 48;
            if (c < 0 || c > 0x3f) fail(p, fmt::format("'{}' is not a COCO RLE character", text[p]));
            if (shift > 40) fail(start, "a count longer than any image");
            x |= std::int64_t(c & 0x1f) << shift;
            shift += 5;
            more = (c & 0x20) != 0;
            if (!more && (c & 0x10)) x |= ~std::int64_t(0) << shift;  // sign-extend
        }
        if (counts.size() > 2) x += std::int64_t(counts[counts.size() - 2]);
        if (x < 0 || x > std::int64_t(UINT32_MAX)) fail(start, fmt::format("a count of {}", x));
        counts.push_back(std::uint32_t(x));
    }
    return counts;
}

}  // namespace cryptomatte
