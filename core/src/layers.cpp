#include "layers.h"
#include "ascii.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <map>
#include <optional>

namespace cryptomatte {

namespace {

// Component index 0..3 for R/G/B/A: one letter in either case, or the long name in any
// case (Nuke writes red, Fusion RED).
std::optional<int> component_index(std::string_view suffix) {
    static constexpr std::array<std::string_view, 4> kLong = {"red", "green", "blue", "alpha"};
    for (int c = 0; c < 4; ++c) {
        const std::string_view name = kLong[c];
        if (suffix.size() == 1 && (suffix[0] | 0x20) == name[0]) return c;
        if (suffix.size() == name.size() &&
            std::equal(suffix.begin(), suffix.end(), name.begin(),
                       [](char a, char b) { return (a | 0x20) == b; }))
            return c;
    }
    return std::nullopt;
}


// `base` without the part prefix, when it carries one.
std::string_view strip_part_prefix(std::string_view base, const std::string& part_name) {
    if (!part_name.empty() && base.size() > part_name.size() + 1 && base.starts_with(part_name) &&
        base[part_name.size()] == '.')
        return base.substr(part_name.size() + 1);
    return base;
}

}  // namespace

const char* to_string(ChannelType type) noexcept {
    switch (type) {
        case ChannelType::UInt: return "uint";
        case ChannelType::Half: return "half";
        case ChannelType::Float: return "float";
    }
    return "unknown";
}

std::pair<std::string_view, std::string_view> split_layer_channel(std::string_view channel) {
    const auto dot = channel.rfind('.');
    if (dot == std::string_view::npos) return {{}, channel};
    return {channel.substr(0, dot), channel.substr(dot + 1)};
}

namespace {

using LayerChannels = std::map<int, std::array<std::optional<ChannelRef>, 4>>;  // number -> component

struct Found {
    LayerChannels layers;
    std::vector<std::pair<int, ChannelRef>> preview;  // (component, channel)
};

// The channels of `<name>NN.<suffix>` and of the preview `<name>.<suffix>`.
Found find_channels(const std::vector<PartChannels>& parts, std::string_view name,
                    const std::string& file, const std::string& type_name) {
    Found found;
    for (const PartChannels& part : parts) {
        for (const auto& [channel, type] : part.channels) {
            const auto [full_base, suffix] = split_layer_channel(channel);
            const auto component = component_index(suffix);
            if (!component) continue;
            for (std::string_view base : {full_base, strip_part_prefix(full_base, part.part_name)}) {
                if (base == name) {
                    found.preview.emplace_back(*component, ChannelRef{part.part, channel, type});
                    break;
                }
                // Exactly <name> + two digits: never the preview, never <name>1 or <name>001.
                if (base.size() == name.size() + 2 && base.starts_with(name) &&
                    detail::is_ascii_digit(base[base.size() - 2]) && detail::is_ascii_digit(base[base.size() - 1])) {
                    const int number = (base[base.size() - 2] - '0') * 10 + (base.back() - '0');
                    auto& slot = found.layers[number][*component];
                    if (slot && slot->name != channel)
                        throw Error(file, type_name,
                                    fmt::format("rank channel {} is given twice ('{}' and '{}')",
                                                std::string(base) + "." + std::string(suffix),
                                                slot->name, channel));
                    slot = ChannelRef{part.part, channel, type};
                    break;
                }
            }
        }
    }
    return found;
}

}  // namespace

std::vector<std::string> nuke_layer_names(std::string_view name) {
    // Per character (Nuke's Python 3 gizmo) and per byte (older hosts) for UTF-8 names.
    std::string by_char;
    std::string by_byte;
    for (std::size_t i = 0; i < name.size(); ++i) {
        const auto c = static_cast<unsigned char>(name[i]);
        const bool legal = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || detail::is_ascii_digit(name[i]) ||
                           c == '_' || c == '-';
        by_byte += legal ? name[i] : '_';
        if ((c & 0xc0) != 0x80) by_char += legal ? name[i] : '_';  // continuation bytes fold in
    }
    std::vector<std::string> out;
    for (std::string legal : {by_char, by_byte}) {
        if (!name.empty() && detail::is_ascii_digit(name[0])) legal.insert(legal.begin(), '_');
        if (legal != name && std::find(out.begin(), out.end(), legal) == out.end())
            out.push_back(std::move(legal));
    }
    return out;
}

RankLayout find_rank_layout(const std::vector<PartChannels>& parts, std::string_view type_name,
                            const std::string& file) {
    const std::string name(type_name);
    // The exact name first, then the forms Nuke gives it when it writes the file again.
    Found found = find_channels(parts, type_name, file, name);
    std::string channel_name = name;
    if (found.layers.empty())
        for (const std::string& legal : nuke_layer_names(type_name)) {
            Found again = find_channels(parts, legal, file, name);
            if (again.layers.empty()) continue;
            found = std::move(again);
            channel_name = legal;
            break;
        }
    LayerChannels& layers = found.layers;
    std::vector<std::pair<int, ChannelRef>>& preview = found.preview;
    RankLayout layout;

    // Headers list channels alphabetically; people read previews as R, G, B, A.
    std::stable_sort(preview.begin(), preview.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    for (auto& [component, ref] : preview) layout.preview.push_back(std::move(ref));

    if (layers.empty()) {
        std::string tried;
        for (const std::string& legal : nuke_layer_names(type_name)) tried += fmt::format(" or {}00.R", legal);
        throw Error(file, name, fmt::format("no rank channels ({}00.R{}, ...) found", name, tried));
    }

    int expected = 0;
    for (const auto& [number, components] : layers) {
        const std::string layer = fmt::format("{}{:02d}", channel_name, number);
        if (number != expected)
            throw Error(file, name,
                        fmt::format("rank layer {}{:02d} is missing (found {})", channel_name,
                                    expected, layer));
        const bool last = std::next(layers.find(number)) == layers.end();
        for (int pair = 0; pair < 2; ++pair) {
            const auto& id = components[2 * pair];
            const auto& coverage = components[2 * pair + 1];
            if (!id && !coverage) {
                // Only the last layer may stop after its first rank.
                if (pair == 1 && last) break;
                throw Error(file, name,
                            fmt::format("rank layer {} has no channels for rank {}", layer,
                                        2 * number + pair));
            }
            if (!id || !coverage)
                throw Error(file, name,
                            fmt::format("rank layer {} has no {} channel for rank {}", layer,
                                        id ? "coverage" : "ID", 2 * number + pair));
            for (const ChannelRef* ref : {&*id, &*coverage}) {
                if (ref->type == ChannelType::UInt)
                    throw Error(file, name,
                                fmt::format("rank channel {} is uint; it must be float", ref->name));
                if (ref->type == ChannelType::Half) layout.has_half_ranks = true;
            }
            layout.ranks.push_back({*id, *coverage});
        }
        layout.rank_layers.push_back(layer);
        ++expected;
    }
    return layout;
}

}  // namespace cryptomatte
