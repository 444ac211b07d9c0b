#include <cryptomatte/image.h>
#include "layers.h"

#include "ascii.h"

#include <algorithm>
#include <map>

namespace cryptomatte {

namespace {

// 0, 1, 2 for red, green, blue; 3 for alpha; -1 for anything else.
int component(std::string_view suffix) {
    const std::string s = detail::ascii_lower(suffix);
    if (s == "r" || s == "red") return 0;
    if (s == "g" || s == "green") return 1;
    if (s == "b" || s == "blue") return 2;
    if (s == "a" || s == "alpha") return 3;
    return -1;
}

bool ends_with_combined(const std::string& name) {
    const std::string l = detail::ascii_lower(name);
    return l == "combined" || (l.size() > 9 && l.ends_with(".combined"));
}

}  // namespace

std::string ColourLayer::label() const { return name.empty() ? "R, G, B" : name; }

std::vector<ColourLayer> colour_layers(const std::vector<std::string>& channels) {
    struct Found {
        std::size_t first = 0;  // position of its first channel
        std::array<std::string, 4> channels;
    };
    std::map<std::string, Found> layers;
    for (std::size_t i = 0; i < channels.size(); ++i) {
        const auto [layer, suffix] = split_layer_channel(channels[i]);
        const int c = component(suffix);
        if (c < 0) continue;
        auto [it, added] = layers.try_emplace(std::string(layer), Found{i, {}});
        if (it->second.channels[static_cast<std::size_t>(c)].empty())
            it->second.channels[static_cast<std::size_t>(c)] = channels[i];
    }
    std::vector<std::pair<std::size_t, ColourLayer>> found;
    for (auto& [name, f] : layers) {
        if (f.channels[0].empty() || f.channels[1].empty() || f.channels[2].empty()) continue;
        // The unnamed layer sorts first.
        found.emplace_back(name.empty() ? 0 : f.first + 1,
                           ColourLayer{name, {f.channels[0], f.channels[1], f.channels[2]}, f.channels[3]});
    }
    std::stable_sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<ColourLayer> out;
    for (auto& [position, layer] : found) out.push_back(std::move(layer));
    return out;
}

std::optional<ColourLayer> find_beauty(const std::vector<ColourLayer>& layers) {
    const auto first = [&](auto&& pred) -> std::optional<ColourLayer> {
        const auto it = std::find_if(layers.begin(), layers.end(), pred);
        return it == layers.end() ? std::nullopt : std::optional<ColourLayer>(*it);
    };
    if (auto l = first([](const ColourLayer& l) { return l.name.empty(); })) return l;
    if (auto l = first([](const ColourLayer& l) { return ends_with_combined(l.name); })) return l;
    if (auto l = first([](const ColourLayer& l) { return detail::ascii_lower(l.name) == "rgba" || detail::ascii_lower(l.name) == "beauty"; }))
        return l;
    if (layers.size() == 1) return layers.front();
    return std::nullopt;
}

}  // namespace cryptomatte
