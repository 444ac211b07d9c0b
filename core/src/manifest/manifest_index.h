// Internal: the manifest's name and ID indexes.
#pragma once

#include <cryptomatte/manifest.h>

#include "huge_pages.h"
#include "manifest/manifest_text.h"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

namespace cryptomatte::detail {

// The name and ID indexes are open-addressing tables of 64-bit slots: the key (the
// name's hash, or the ID itself) in the high half, the entry's index + 1 in the low
// half, 0 when free. No allocation per name, unlike node maps, which on a million names
// cost more than the JSON parse. At most half full, so probe runs are short. The low
// half limits a manifest to 2^32 - 1 names; a 1 GiB sidecar holds at most 77 million.
inline constexpr std::uint64_t kFree = 0;

inline std::uint32_t slot_key(std::uint64_t slot) { return static_cast<std::uint32_t>(slot >> 32); }
inline std::size_t slot_entry(std::uint64_t slot) { return static_cast<std::uint32_t>(slot) - 1; }
inline std::uint64_t make_slot(std::uint32_t key, std::size_t entry) {
    return std::uint64_t(key) << 32 | (entry + 1);
}

// The slot with `key` whose entry passes `same`, or the free slot where it would go.
template <class Same>
std::size_t probe(const std::vector<std::uint64_t>& slots, std::uint32_t key, Same same) {
    const std::size_t mask = slots.size() - 1;
    // Fibonacci hashing spreads structured keys (small hand-made IDs) over the table.
    const int bits = std::countr_zero(slots.size());
    std::size_t i = (std::uint64_t(key) * 0x9e3779b97f4a7c15u) >> (64 - bits);
    while (slots[i] != kFree && !(slot_key(slots[i]) == key && same(slot_entry(slots[i]))))
        i = (i + 1) & mask;
    return i;
}

template <class Same>
std::optional<std::size_t> lookup(const std::vector<std::uint64_t>& slots, std::uint32_t key,
                                  Same same) {
    if (slots.empty()) return std::nullopt;
    const std::uint64_t slot = slots[probe(slots, key, same)];
    if (slot == kFree) return std::nullopt;
    return slot_entry(slot);
}

// Probes that match on the key alone (IDs are their own key), and probes that look for a
// free slot (re-inserting names, whose 32-bit hashes can coincide).
inline bool key_is_enough(std::size_t) { return true; }
inline bool free_only(std::size_t) { return false; }

inline void reserve_slots(std::vector<std::uint64_t>& slots, std::size_t count) {
    if (count * 2 <= slots.size()) return;
    const std::size_t size = std::bit_ceil(std::max<std::size_t>(16, count * 2));
    std::vector<std::uint64_t> bigger;
    reserve_huge(bigger, size);
    bigger.assign(size, kFree);
    for (const std::uint64_t slot : slots)
        if (slot != kFree) bigger[probe(bigger, slot_key(slot), free_only)] = slot;
    slots.swap(bigger);
}

// The slot of `name`, or the free one for it, with room for one more name.
inline std::uint64_t& name_slot(std::vector<std::uint64_t>& by_name,
                         const std::vector<ManifestEntry>& entries, std::string_view name,
                         std::uint32_t hash) {
    reserve_slots(by_name, entries.size() + 1);
    return by_name[probe(by_name, hash, [&](std::size_t i) { return entries[i].name == name; })];
}

inline void index_id(std::vector<std::uint64_t>& by_id,
              std::unordered_map<Id, std::vector<std::size_t>>& collided, Id id,
              std::size_t entry) {
    reserve_slots(by_id, entry + 1);
    std::uint64_t& slot = by_id[probe(by_id, id, key_is_enough)];
    if (slot == kFree) slot = make_slot(id, entry);
    else collided[id].push_back(entry);
}

// Indexes the parsed names in one pass after parsing: consecutive probes overlap their
// cache misses, where a probe between two parser steps waits for memory (a fifth of the
// parse time on a million names). A repeated name gives its value to its first entry and
// is dropped, as JSON readers keep the last value.
inline void index_names(std::vector<ManifestEntry>& entries, std::vector<std::uint32_t>& hashes,
                 std::vector<std::uint64_t>& by_name, std::vector<std::string>& warnings) {
    reserve_slots(by_name, entries.size());
    std::vector<bool> repeated;
    for (std::size_t i = 0; i < entries.size(); ++i) {
        const auto same_name = [&](std::size_t j) { return entries[j].name == entries[i].name; };
        std::uint64_t& slot = by_name[probe(by_name, hashes[i], same_name)];
        if (slot == kFree) {
            slot = make_slot(hashes[i], i);
            continue;
        }
        ManifestEntry& first = entries[slot_entry(slot)];
        warnings.push_back(fmt::format(
            "manifest entry {} appears more than once; its later value {} replaces {}",
            as_literal(first.name), id_to_hex(entries[i].id), id_to_hex(first.id)));
        first.id = entries[i].id;
        repeated.resize(entries.size());
        repeated[i] = true;
    }
    if (repeated.empty()) return;

    std::size_t kept = 0;
    for (std::size_t i = 0; i < entries.size(); ++i) {
        if (repeated[i]) continue;
        if (kept != i) {
            entries[kept] = std::move(entries[i]);
            hashes[kept] = hashes[i];
        }
        ++kept;
    }
    entries.resize(kept);
    std::fill(by_name.begin(), by_name.end(), kFree);
    for (std::size_t i = 0; i < kept; ++i)
        by_name[probe(by_name, hashes[i], free_only)] = make_slot(hashes[i], i);
}

}  // namespace cryptomatte::detail
