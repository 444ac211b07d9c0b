#include <cryptomatte/nodes/encryptomatte.h>
#include <cryptomatte/parallel.h>

#include "exr/exr_access.h"
#include "type_name.h"

#include <fmt/format.h>

#include <algorithm>

namespace cryptomatte {

Encryptomatte::Encryptomatte()
    : Node({
          // "layer" is the type's name; the parameter keeps the name saved node graphs use.
          string_param("layer", "CryptoObject", "type to create or extend"),
          string_param("name", "", "name of the matte (required)"),
          string_param("matte_channel", "A", "channel of the matte input"),
          choice_param("merge", {"over", "under"}, "the matte over or under the type"),
          int_param("ranks", 6, 1, 64, "ranks to keep"),
      }) {}

Frame Encryptomatte::evaluate(std::span<const Frame* const> inputs, const std::optional<Box>& region_,
                              int threads) const {
    check_inputs(inputs);
    const Frame& base = *inputs[0];
    const Frame& matte_frame = *inputs[1];
    const Parameters& p = parameters();
    // The type to extend as Frame::cryptomatte finds it (crypto_object is ViewLayer.CryptoObject
    // when no other type matches), so a loose name never adds a second type beside the first.
    std::string type_name = p.get_string("layer");
    {
        std::vector<std::string> names;
        for (const LoadedType& t : base.cryptomattes) names.push_back(t.name);
        for (const UnloadedType& u : base.unloaded) names.push_back(u.name);
        if (const auto at = match_type_name(type_name, names)) type_name = names[*at];
    }
    const std::string& name = p.get_string("name");
    // What is wrong with the matte is said of the matte's file; what is wrong with the type, of the image's.
    const std::string matte_file = matte_frame.source.string();
    if (name.empty()) throw Error(matte_file, type_name, "Encryptomatte: the matte needs a name");
    const auto matte_channel = matte_frame.image.find_channel(p.get_string("matte_channel"));
    if (!matte_channel)
        throw Error(matte_file, type_name, fmt::format("Encryptomatte: the matte input has no channel '{}'",
                                                       p.get_string("matte_channel")));
    const FloatImage& matte = matte_frame.image;

    const Box matte_display = matte.display_window.empty() ? matte.window : matte.display_window;
    Box display = base.display_window();
    // A matte of another size or placement would land in a corner of the image, silently.
    if (!display.empty() && matte_display != display) {
        if (matte_display.width() != display.width() || matte_display.height() != display.height())
            throw Error(matte_file, type_name,
                        fmt::format("Encryptomatte: the matte is {}x{} but the image is {}x{}; every matte "
                                    "must have the image's size",
                                    matte_display.width(), matte_display.height(), display.width(), display.height()));
        throw Error(matte_file, type_name,
                    fmt::format("Encryptomatte: the matte's display window ({}, {}) - ({}, {}) is not the image's "
                                "({}, {}) - ({}, {})",
                                matte_display.xmin, matte_display.ymin, matte_display.xmax, matte_display.ymax,
                                display.xmin, display.ymin, display.xmax, display.ymax));
    }
    if (display.empty()) display = matte_display;
    const Box region = region_.value_or(display);
    const bool over = p.get_string("merge") == "over";
    const auto depth = static_cast<std::size_t>(p.get_int("ranks"));
    const Id new_id = id_from_name(name);

    // A type the input could not decode must not be replaced by a fresh one of the same name.
    for (const UnloadedType& u : base.unloaded)
        if (u.name == type_name)
            throw Error(base.source.string(), type_name,
                        fmt::format("Encryptomatte: cannot extend this type: {}", u.reason));
    Frame output = base;
    LoadedType* existing = output.find_cryptomatte(type_name);
    const bool fresh = existing == nullptr;
    // New ranks and manifest (the input's names plus the matte's); the input's shared ones are untouched.
    RankImage ranks(region, display, depth);
    Manifest manifest = fresh ? Manifest() : *existing->manifest;
    manifest.add(name, new_id);
    const RankImage* old = fresh ? nullptr : existing->ranks.get();

    parallel_for(region.ymin, region.ymax + 1, thread_count(threads),
                         [&](int from, int to) {
        std::vector<std::pair<Id, float>> entries;
        for (int y = from; y < to; ++y)
            for (int x = region.xmin; x <= region.xmax; ++x) {
                entries.clear();
                if (fresh) entries.emplace_back(kBackgroundId, 1.0f);
                else if (old->window().contains(x, y))
                    for (std::size_t r = 0; r < old->rank_count(); ++r)
                        if (const float c = old->coverage_at(x, y, r); c != 0.0f)
                            entries.emplace_back(old->id_at(x, y, r), c);
                const float m = matte.window.contains(x, y) ? matte.at(x, y, *matte_channel) : 0.0f;
                if (m != 0.0f) {
                    float added = m;
                    if (over) {
                        for (auto& e : entries) e.second *= 1.0f - m;
                    } else {
                        float covered = 0.0f;
                        for (const auto& e : entries)
                            if (e.first != kBackgroundId) covered += e.second;
                        added = m * std::max(0.0f, 1.0f - covered);
                        // What the new matte shows under the others, it takes from the background.
                        for (auto& e : entries)
                            if (e.first == kBackgroundId) e.second = std::max(0.0f, e.second - added);
                    }
                    auto same = std::find_if(entries.begin(), entries.end(),
                                             [&](const auto& e) { return e.first == new_id; });
                    if (same != entries.end()) same->second += added;
                    else entries.emplace_back(new_id, added);
                }
                std::erase_if(entries, [](const auto& e) { return e.second == 0.0f; });
                std::sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) {
                    return a.second != b.second ? a.second > b.second : a.first < b.first;
                });
                const std::size_t at = ranks.index(x, y);
                for (std::size_t r = 0; r < std::min(depth, entries.size()); ++r) {
                    ranks.ids(r)[at] = id_to_float(entries[r].first);
                    ranks.coverages(r)[at] = entries[r].second;
                }
            }
    }, 8);

    LoadedType result = make_loaded_type(type_name, std::move(ranks), std::move(manifest));
    if (fresh) output.cryptomattes.push_back(std::move(result));
    else *existing = std::move(result);
    return output;
}

}  // namespace cryptomatte
