#include <cryptomatte/render/sampler.h>

#include <numeric>

namespace cryptomatte::render {

PixelSampler::PixelSampler(int n, std::uint64_t seed)
    : n_(n), seed_(seed), time_order_(std::size_t(n) * n), lens_order_(std::size_t(n) * n) {}

void PixelSampler::shuffle(std::vector<std::uint32_t>& order, Dimension dimension) const {
    std::iota(order.begin(), order.end(), 0u);
    // Fisher–Yates, drawing each swap from the hash.
    for (std::size_t i = order.size(); i > 1; --i) {
        const std::uint64_t bits = sample_hash(x_, y_, std::uint32_t(i), dimension, seed_);
        std::swap(order[i - 1], order[bits % i]);
    }
}

void PixelSampler::start_pixel(int x, int y) {
    x_ = x;
    y_ = y;
    shuffle(time_order_, kTimeOrder);
    shuffle(lens_order_, kLensOrder);
}

CameraSample PixelSampler::sample(int index) const {
    const double n = n_;
    CameraSample s;
    s.film_x = x_ + ((index % n_) + uniform(index, kFilmX)) / n;
    s.film_y = y_ + ((index / n_) + uniform(index, kFilmY)) / n;
    s.time = (time_order_[std::size_t(index)] + uniform(index, kTime)) / (n * n);
    const std::uint32_t lens = lens_order_[std::size_t(index)];
    s.lens_u = ((lens % std::uint32_t(n_)) + uniform(index, kLensU)) / n;
    s.lens_v = ((lens / std::uint32_t(n_)) + uniform(index, kLensV)) / n;
    return s;
}

}  // namespace cryptomatte::render
