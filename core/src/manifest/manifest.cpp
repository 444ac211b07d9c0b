// The manifest's entries and their indexes both ways.
#include <cryptomatte/manifest.h>

#include "manifest/manifest_index.h"
#include "manifest/manifest_text.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>

namespace cryptomatte {

using nlohmann::json;
using namespace detail;

void Manifest::add(std::string name, Id id) {
    const std::uint32_t hash = murmur3_32(name);
    std::uint64_t& slot = name_slot(by_name_, entries_, name, hash);
    if (slot != kFree) return;
    entries_.push_back({std::move(name), id});
    slot = make_slot(hash, entries_.size() - 1);
    index_id(by_id_, collided_, id, entries_.size() - 1);
}

std::optional<Id> Manifest::find(std::string_view name) const {
    const std::optional<std::size_t> entry = lookup(
        by_name_, murmur3_32(name), [&](std::size_t i) { return entries_[i].name == name; });
    if (!entry) return std::nullopt;
    return entries_[*entry].id;
}

bool Manifest::contains(Id id) const { return lookup(by_id_, id, key_is_enough).has_value(); }

std::vector<std::string_view> Manifest::names_for(Id id) const {
    std::vector<std::string_view> names;
    const std::optional<std::size_t> first = lookup(by_id_, id, key_is_enough);
    if (!first) return names;
    names.push_back(entries_[*first].name);
    if (const auto more = collided_.find(id); more != collided_.end())
        for (std::size_t i : more->second) names.push_back(entries_[i].name);
    return names;
}

std::vector<Collision> Manifest::collisions() const {
    std::vector<Collision> out;
    out.reserve(collided_.size());
    for (const auto& [id, more] : collided_) {
        const std::vector<std::string_view> names = names_for(id);
        out.push_back({id, {names.begin(), names.end()}});
    }
    std::sort(out.begin(), out.end(),
              [](const Collision& a, const Collision& b) { return a.id < b.id; });
    return out;
}

std::string Manifest::to_json(const Location& where) const {
    std::string out = "{";
    for (const ManifestEntry& entry : entries_) {
        if (out.size() > 1) out += ',';
        try {
            out += json(entry.name).dump();
        } catch (const json::type_error&) {
            throw Error(where.file, where.type,
                        fmt::format("cannot write manifest: name {} is not valid UTF-8", as_literal(entry.name)));
        }
        out += ":\"";
        out += id_to_hex(entry.id);
        out += '"';
    }
    out += '}';
    return out;
}

Manifest Manifest::unreadable(std::string reason) {
    Manifest m;
    m.unreadable_ = std::move(reason);
    return m;
}

}  // namespace cryptomatte
