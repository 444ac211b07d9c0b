#include <cryptomatte/layers.h>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <map>
#include <optional>

namespace cryptomatte {

namespace {

// Component index 0..3 for R/G/B/A in the three spellings seen in the field.
std::optional<int> component_index(std::string_view suffix) {
    static constexpr std::array<std::array<std::string_view, 3>, 4> kSpellings = {{
        {"R", "r", "red"},
        {"G", "g", "green"},
        {"B", "b", "blue"},
        {"A", "a", "alpha"},
    }};
    for (int c = 0; c < 4; ++c)
        for (std::string_view spelling : kSpellings[c])
            if (suffix == spelling) return c;
    return std::nullopt;
}

bool is_digit(char c) { return c >= '0' && c <= '9'; }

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

RankLayout find_rank_layout(const std::vector<PartChannels>& parts, std::string_view type_name,
                            const std::string& file) {
    const std::string layer_name(type_name);
    // layer number -> component -> channel
    std::map<int, std::array<std::optional<ChannelRef>, 4>> layers;
    std::vector<std::pair<int, ChannelRef>> preview;  // (component, channel)
    RankLayout layout;

    for (const PartChannels& part : parts) {
        for (const auto& [channel, type] : part.channels) {
            const auto [full_base, suffix] = split_layer_channel(channel);
            const auto component = component_index(suffix);
            if (!component) continue;
            for (std::string_view base : {full_base, strip_part_prefix(full_base, part.part_name)}) {
                if (base == type_name) {
                    preview.emplace_back(*component, ChannelRef{part.part, channel, type});
                    break;
                }
                // Exactly <name> + two digits: never the preview, never <name>1 or <name>001.
                if (base.size() == type_name.size() + 2 && base.starts_with(type_name) &&
                    is_digit(base[base.size() - 2]) && is_digit(base[base.size() - 1])) {
                    const int number = (base[base.size() - 2] - '0') * 10 + (base.back() - '0');
                    auto& slot = layers[number][*component];
                    if (slot && slot->name != channel)
                        throw Error(file, layer_name,
                                    fmt::format("rank channel {} is given twice ('{}' and '{}')",
                                                std::string(base) + "." + std::string(suffix),
                                                slot->name, channel));
                    slot = ChannelRef{part.part, channel, type};
                    break;
                }
            }
        }
    }

    // Headers list channels alphabetically; people read previews as R, G, B, A.
    std::stable_sort(preview.begin(), preview.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    for (auto& [component, ref] : preview) layout.preview.push_back(std::move(ref));

    if (layers.empty())
        throw Error(file, layer_name, fmt::format("no rank channels ({}00.R, ...) found", layer_name));

    int expected = 0;
    for (const auto& [number, components] : layers) {
        const std::string layer = fmt::format("{}{:02d}", layer_name, number);
        if (number != expected)
            throw Error(file, layer_name,
                        fmt::format("rank layer {}{:02d} is missing (found {})", layer_name,
                                    expected, layer));
        const bool last = std::next(layers.find(number)) == layers.end();
        for (int pair = 0; pair < 2; ++pair) {
            const auto& id = components[2 * pair];
            const auto& coverage = components[2 * pair + 1];
            if (!id && !coverage) {
                // Only the last layer may stop after its first rank.
                if (pair == 1 && last) break;
                throw Error(file, layer_name,
                            fmt::format("rank layer {} has no channels for rank {}", layer,
                                        2 * number + pair));
            }
            if (!id || !coverage)
                throw Error(file, layer_name,
                            fmt::format("rank layer {} has no {} channel for rank {}", layer,
                                        id ? "coverage" : "ID", 2 * number + pair));
            for (const ChannelRef* ref : {&*id, &*coverage}) {
                if (ref->type == ChannelType::UInt)
                    throw Error(file, layer_name,
                                fmt::format("rank channel {} is uint; it must be float", ref->name));
                if (ref->type == ChannelType::Half) layout.has_half_ranks = true;
            }
            layout.ranks.push_back({*id, *coverage});
        }
        layout.layers.push_back(layer);
        ++expected;
    }
    return layout;
}

}  // namespace cryptomatte
