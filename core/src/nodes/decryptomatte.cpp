#include <cryptomatte/matte.h>

#include "nodes/decrypt_channels.h"
#include <cryptomatte/matte_list.h>
#include <cryptomatte/nodes/decryptomatte.h>

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <set>

namespace cryptomatte {

Decryptomatte::Decryptomatte()
    : Node({
          // "layer" is the type's name; the parameter keeps the name saved node graphs use.
          string_param("layer", "", "Cryptomatte type; empty when there is one"),
          string_param("matte_list", "", "names to extract, one channel each"),
          bool_param("all", false, "one channel for every manifest name"),
          bool_param("clamp", false, "clamp the mattes to [0, 1]"),
          string_param("prefix", "", "put before every channel name, e.g. 'matte.'"),
      }) {}

void check_channel_prefix(std::string_view prefix) {
    for (const char c : prefix)
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '.'))
            throw Error(fmt::format("Decryptomatte: the channel prefix '{}' may hold only letters, digits, '_' and '.'",
                                    prefix));
}

std::string sanitize_channel_name(std::string_view name) {
    std::string out;
    for (char c : name) {
        const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
        out += keep ? c : '_';
    }
    if (out.empty() || (out[0] >= '0' && out[0] <= '9')) out.insert(out.begin(), '_');
    return out;
}

std::vector<IdSet> decrypt_id_sets(const std::vector<DecryptChannel>& channels) {
    std::vector<IdSet> sets;
    for (const DecryptChannel& c : channels) sets.push_back(c.ids);
    return sets;
}

std::vector<std::string> decrypt_channel_names(const std::vector<DecryptChannel>& channels) {
    std::vector<std::string> names;
    for (const DecryptChannel& c : channels) names.push_back(c.channel);
    return names;
}

std::string decrypt_channel_attribute(std::string_view channel) {
    return "decryptomatte/channel/" + std::string(channel);
}

void record_decrypt_metadata(FloatImage& image, std::string_view type,
                             const std::vector<DecryptChannel>& channels) {
    image.metadata["decryptomatte/layer"] = std::string(type);  // the key keeps its old name
    for (const DecryptChannel& c : channels) image.metadata[decrypt_channel_attribute(c.channel)] = c.name;
}

std::vector<NamedStem> unique_stems(const std::vector<std::pair<std::string, Id>>& named) {
    std::set<std::string> used_names;
    std::vector<std::pair<std::string, std::string>> bases;  // (base, name) of each new name
    std::map<std::string, int> base_count;
    for (const auto& [name, id] : named) {
        if (!used_names.insert(name).second) continue;
        std::string base = name.starts_with('<') ? "id_" + id_to_hex(id) : sanitize_channel_name(name);
        // "кролик" would be "____________": the ID tells such names apart.
        if (std::none_of(base.begin(), base.end(), [](char c) { return c != '_'; })) base.clear();
        ++base_count[base];
        bases.emplace_back(std::move(base), name);
    }
    std::vector<NamedStem> stems;
    std::set<std::string> used_stems;
    std::size_t b = 0;
    for (const auto& [name, id] : named) {
        if (b == bases.size() || bases[b].second != name) continue;  // a repeated name
        const std::string& base = bases[b++].first;
        // Names that would collide all get their ID, so each keeps its stem whatever else is selected.
        std::string stem = base.empty() || base_count[base] > 1 ? fmt::format("{}_{}", base, id_to_hex(id)) : base;
        const std::string unique = stem;
        for (int n = 2; !used_stems.insert(stem).second; ++n) stem = fmt::format("{}_{}", unique, n);
        stems.push_back({name, id, std::move(stem)});
    }
    return stems;
}

std::vector<DecryptChannel> Decryptomatte::plan(const Manifest& manifest, Warnings* warnings,
                                                const Location& where) const {
    std::vector<std::pair<std::string, Id>> named;  // (name, id), in output order
    if (parameters().get_bool("all")) {
        for (const ManifestEntry& e : manifest.entries()) named.emplace_back(e.name, e.id);
    } else {
        const MatteList list = MatteList::parse(parameters().get_string("matte_list"), where);
        if (list.empty()) throw Error(where.file, where.type, "Decryptomatte: nothing selected; give a matte list or all");
        std::vector<MatteEntry> exclusions;
        for (const MatteEntry& e : list.entries())
            if (e.exclude) exclusions.push_back(e);
        const IdSet excluded = exclusions.empty() ? IdSet{} : [&] {
            std::vector<MatteEntry> as_inclusions = exclusions;
            for (MatteEntry& e : as_inclusions) e.exclude = false;
            return MatteList(as_inclusions).resolve(&manifest);
        }();
        // Expand patterns to names, then warn about what matched nothing.
        list.resolve(&manifest, warnings, where);
        if (exclusions.size() == list.entries().size()) {
            // Only exclusions: every name but those, as MatteList::resolve selects them.
            for (const ManifestEntry& e : manifest.entries()) named.emplace_back(e.name, e.id);
        } else {
            const MatteList expanded = list.expanded(manifest);
            for (const MatteEntry& e : expanded.entries()) {
                if (e.exclude) continue;
                if (e.kind == MatteEntry::Kind::Id) named.emplace_back(e.format(), e.id);
                else {
                    const auto id = manifest.find(e.text);
                    named.emplace_back(e.text, id ? *id : id_from_name(e.text));
                }
            }
        }
        std::erase_if(named, [&](const auto& n) { return excluded.count(n.second) != 0; });
    }

    const std::string& prefix = parameters().get_string("prefix");
    check_channel_prefix(prefix);
    std::vector<DecryptChannel> channels;
    for (NamedStem& n : unique_stems(named)) channels.push_back({prefix + n.stem, n.name, {n.id}, n.stem});
    return channels;
}

Frame Decryptomatte::evaluate(std::span<const Frame* const> inputs, const std::optional<Box>& region,
                              int threads) const {
    check_inputs(inputs);
    const LoadedType& type = inputs[0]->cryptomatte(parameters().get_string("layer"));
    const std::vector<DecryptChannel> channels = plan(*type.manifest, nullptr, inputs[0]->where(type.name));
    MatteOptions options;
    options.clamp = parameters().get_bool("clamp");
    Frame output;
    output.source = inputs[0]->source;
    output.image = compute_mattes(*type.ranks, decrypt_id_sets(channels), options, decrypt_channel_names(channels), region, threads);
    record_decrypt_metadata(output.image, type.name, channels);
    return output;
}

}  // namespace cryptomatte
