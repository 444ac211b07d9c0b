#include <cryptomatte/id.h>

#include <fmt/format.h>

#include <bit>
#include <charconv>
#include <cmath>

namespace cryptomatte {

namespace {

std::uint32_t rotl32(std::uint32_t x, int r) noexcept { return (x << r) | (x >> (32 - r)); }

std::uint32_t load_le32(const unsigned char* p) noexcept {
    return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 |
           std::uint32_t(p[3]) << 24;
}

}  // namespace

std::uint32_t murmur3_32(std::string_view data, std::uint32_t seed) noexcept {
    constexpr std::uint32_t c1 = 0xcc9e2d51;
    constexpr std::uint32_t c2 = 0x1b873593;
    const auto* bytes = reinterpret_cast<const unsigned char*>(data.data());
    const std::size_t len = data.size();
    const std::size_t nblocks = len / 4;
    std::uint32_t h = seed;

    for (std::size_t i = 0; i < nblocks; ++i) {
        std::uint32_t k = load_le32(bytes + 4 * i);
        k *= c1;
        k = rotl32(k, 15);
        k *= c2;
        h ^= k;
        h = rotl32(h, 13);
        h = h * 5 + 0xe6546b64;
    }

    const unsigned char* tail = bytes + 4 * nblocks;
    std::uint32_t k = 0;
    switch (len & 3) {
        case 3: k ^= std::uint32_t(tail[2]) << 16; [[fallthrough]];
        case 2: k ^= std::uint32_t(tail[1]) << 8; [[fallthrough]];
        case 1:
            k ^= tail[0];
            k *= c1;
            k = rotl32(k, 15);
            k *= c2;
            h ^= k;
    }

    h ^= static_cast<std::uint32_t>(len);
    h ^= h >> 16;
    h *= 0x85ebca6b;
    h ^= h >> 13;
    h *= 0xc2b2ae35;
    h ^= h >> 16;
    return h;
}

Id apply_exponent_fix(std::uint32_t hash) noexcept {
    const std::uint32_t exponent = (hash >> 23) & 0xffu;
    if (exponent == 0 || exponent == 255) hash ^= 1u << 23;
    return hash;
}

float uint32_to_float32(std::uint32_t hash) noexcept { return id_to_float(apply_exponent_fix(hash)); }

Id id_from_name(std::string_view name) noexcept { return apply_exponent_fix(murmur3_32(name)); }

std::string id_to_hex(Id id) { return fmt::format("{:08x}", id); }

std::optional<std::uint32_t> parse_hex32(std::string_view text) noexcept {
    if (text.size() != 8) return std::nullopt;
    std::uint32_t value = 0;
    for (char c : text) {
        int digit;
        if (c >= '0' && c <= '9') digit = c - '0';
        else if (c >= 'a' && c <= 'f') digit = c - 'a' + 10;
        else if (c >= 'A' && c <= 'F') digit = c - 'A' + 10;
        else return std::nullopt;
        value = value << 4 | static_cast<std::uint32_t>(digit);
    }
    return value;
}

std::optional<Id> parse_float_id(std::string_view text) noexcept {
    if (text.size() >= 2 && text.front() == '<' && text.back() == '>')
        text = text.substr(1, text.size() - 2);
    // from_chars is locale-independent (a Qt host may set a comma locale); it takes
    // no '+', which users do type.
    if (!text.empty() && text.front() == '+') text.remove_prefix(1);
    if (text.empty()) return std::nullopt;
    double value = 0.0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
    if (!std::isfinite(value)) return std::nullopt;
    const auto rounded = static_cast<float>(value);
    if (!std::isfinite(rounded)) return std::nullopt;
    return id_from_float(rounded);
}

std::string format_float_id(Id id) { return fmt::format("<{}>", fmt::format("{:.12g}", id_to_float(id))); }

}  // namespace cryptomatte
