// Cryptomatte IDs: MurmurHash3_x86_32 of the UTF-8 name, turned into a float whose
// exponent is never 0 or 255. An Id is the 32-bit pattern of that float; IDs are
// always compared bit for bit, never as floats.
#pragma once

#include <bit>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_set>

namespace cryptomatte {

using Id = std::uint32_t;

// Pixel ID 0.0 means "nothing here" (the background), whatever the manifest says.
inline constexpr Id kBackgroundId = 0;

// MurmurHash3_x86_32 over the bytes of `data`.
std::uint32_t murmur3_32(std::string_view data, std::uint32_t seed = 0) noexcept;

// The spec's exponent fix: if the exponent bits are 0 or 255, flip bit 23, so the
// bits never form a denormal, an infinity or a NaN. Idempotent on fixed values.
Id apply_exponent_fix(std::uint32_t hash) noexcept;

// The float that the pixels store for `hash` (the spec's uint32_to_float32).
float uint32_to_float32(std::uint32_t hash) noexcept;

Id id_from_name(std::string_view name) noexcept;

// Inline: the matte and pick loops call them once per pixel and rank.
inline float id_to_float(Id id) noexcept { return std::bit_cast<float>(id); }
inline Id id_from_float(float value) noexcept { return std::bit_cast<Id>(value); }

// 8 lowercase hex digits of the bits, as manifests store them.
std::string id_to_hex(Id id);
// Exactly 8 hex digits (either case), or nothing.
std::optional<std::uint32_t> parse_hex32(std::string_view text) noexcept;

// A decimal ID as a user types it, with or without the <>: "<1.2e-5>" or "1.2e-5".
// Parsed as double, rounded to float32, and returned as bits.
std::optional<Id> parse_float_id(std::string_view text) noexcept;
// "<%.12g>", as the Nuke gizmo prints IDs that have no name.
std::string format_float_id(Id id);

// A set of IDs: what a matte list resolves to, and what a matte sums coverage over.
using IdSet = std::unordered_set<Id>;

}  // namespace cryptomatte
