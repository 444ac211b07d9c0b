// Deterministic sampling: every random number is a hash of (pixel, sample index, dimension,
// seed), never a stream shared between pixels, so a render is bit-identical at any thread
// count and tile order (as pbrt's samplers are).
#pragma once

#include <cstdint>
#include <vector>

namespace cryptomatte::render {

// A strong 64-bit mix (the splitmix64 finaliser).
constexpr std::uint64_t mix64(std::uint64_t z) {
    z ^= z >> 30;
    z *= 0xbf58476d1ce4e5b9ull;
    z ^= z >> 27;
    z *= 0x94d049bb133111ebull;
    z ^= z >> 31;
    return z;
}

constexpr std::uint64_t sample_hash(int x, int y, std::uint32_t index, std::uint32_t dimension,
                                    std::uint64_t seed) {
    const std::uint64_t pixel =
        (std::uint64_t(std::uint32_t(x)) << 32) | std::uint64_t(std::uint32_t(y));
    const std::uint64_t where = (std::uint64_t(index) << 32) | dimension;
    return mix64(mix64(seed + 0x9e3779b97f4a7c15ull) ^ mix64(pixel) ^ mix64(where ^ (pixel << 1)));
}

// A uniform double in [0, 1) from the top 53 bits.
constexpr double to_unit(std::uint64_t bits) { return double(bits >> 11) * 0x1.0p-53; }

// Where one camera sample looks: film position in raster coordinates (pixel (x, y) covers
// [x, x+1) × [y, y+1)), lens position and shutter time in [0, 1).
struct CameraSample {
    double film_x = 0.0;
    double film_y = 0.0;
    double lens_u = 0.0;
    double lens_v = 0.0;
    double time = 0.0;
};

// n × n stratified (jittered) samples per pixel. Time takes n² 1-D strata and the lens n × n
// strata of its own, each through a per-pixel random permutation, so all three are
// stratified and none is correlated with another (pbrt's stratified sampler does the same).
class PixelSampler {
public:
    PixelSampler(int n, std::uint64_t seed);

    int strata() const noexcept { return n_; }
    int count() const noexcept { return n_ * n_; }

    void start_pixel(int x, int y);
    CameraSample sample(int index) const;

private:
    enum Dimension : std::uint32_t {
        kFilmX,
        kFilmY,
        kTime,
        kLensU,
        kLensV,
        kTimeOrder,
        kLensOrder
    };
    double uniform(int index, Dimension dimension) const {
        return to_unit(sample_hash(x_, y_, std::uint32_t(index), dimension, seed_));
    }
    void shuffle(std::vector<std::uint32_t>& order, Dimension dimension) const;

    int n_;
    std::uint64_t seed_;
    int x_ = 0;
    int y_ = 0;
    std::vector<std::uint32_t> time_order_;
    std::vector<std::uint32_t> lens_order_;
};

}  // namespace cryptomatte::render
