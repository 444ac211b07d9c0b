#include <cryptomatte/dataset.h>
#include <cryptomatte/labels.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <sstream>

namespace cryptomatte {

namespace {

Error bad_categories(const Location& where, std::string reason) {
    return Error(where.file, where.type, "categories: " + std::move(reason), "bad-categories");
}

}  // namespace

CategoryMap CategoryMap::from_entries(const std::vector<std::pair<std::string, std::string>>& entries,
                                      const Location& where) {
    CategoryMap map;
    map.kind_ = Kind::Entries;
    for (const auto& [list, category] : entries) {
        if (category.empty()) throw bad_categories(where, fmt::format("\"{}\": the category is empty", list));
        try {
            MatteList parsed = MatteList::parse(list);
            if (parsed.empty()) throw bad_categories(where, fmt::format("\"{}\": the matte list is empty", list));
            map.entries_.emplace_back(std::move(parsed), category);
        } catch (const Error& e) {
            if (e.code() == "bad-categories") throw;
            throw bad_categories(where, fmt::format("\"{}\": {}", list, e.reason()));
        }
    }
    return map;
}

CategoryMap CategoryMap::read_json(const std::filesystem::path& path) {
    const Location where{path.string(), ""};
    std::ifstream in(path, std::ios::binary);
    if (!in) throw bad_categories(where, "cannot be read");
    std::stringstream text;
    text << in.rdbuf();
    nlohmann::ordered_json json;
    try {
        json = nlohmann::ordered_json::parse(text.str());
    } catch (const nlohmann::json::parse_error& e) {
        throw bad_categories(where, fmt::format("not JSON ({})", e.what()));
    }
    if (!json.is_object())
        throw bad_categories(where, "expected an object of matte lists to categories, {\"tree*\": \"vegetation\"}");
    std::vector<std::pair<std::string, std::string>> entries;
    for (const auto& [list, category] : json.items()) {
        if (!category.is_string())
            throw bad_categories(where, fmt::format("\"{}\": the category is {}, not a string", list, category.type_name()));
        entries.emplace_back(list, category.get<std::string>());
    }
    return from_entries(entries, where);
}

CategoryMap CategoryMap::by_namespace() {
    CategoryMap map;
    map.kind_ = Kind::Namespace;
    return map;
}

std::vector<std::optional<std::string>> CategoryMap::categorise(
    const std::vector<std::pair<Id, std::string>>& instances, const Manifest* manifest) const {
    std::vector<std::optional<std::string>> out;
    out.reserve(instances.size());
    switch (kind_) {
        case Kind::One:
            out.assign(instances.size(), std::string(kDefaultCategory));
            break;
        case Kind::Namespace:
            for (const auto& [id, name] : instances) {
                const std::size_t cut = name.find_last_of(":/");
                out.emplace_back(cut == std::string::npos || cut == 0 ? std::string(kDefaultCategory)
                                                                      : name.substr(0, cut));
            }
            break;
        case Kind::Entries: {
            // Each entry resolved once per frame, as a selection is.
            std::vector<IdSet> selected;
            selected.reserve(entries_.size());
            for (const auto& [list, category] : entries_) selected.push_back(list.resolve(manifest));
            for (const auto& [id, name] : instances) {
                std::optional<std::string> category;
                for (std::size_t e = 0; e < entries_.size() && !category; ++e)
                    if (selected[e].count(id)) category = entries_[e].second;
                out.push_back(std::move(category));
            }
            break;
        }
    }
    return out;
}

std::vector<std::string> CategoryMap::declared() const {
    switch (kind_) {
        case Kind::One: return {kDefaultCategory};
        case Kind::Namespace: return {};
        case Kind::Entries: break;
    }
    std::vector<std::string> names;
    for (const auto& [list, category] : entries_)
        if (std::find(names.begin(), names.end(), category) == names.end()) names.push_back(category);
    return names;
}

FrameAnnotations annotate_frame(const CryptomatteFile& file, const CryptomatteType& type,
                                const AnnotateOptions& options, int threads) {
    const Box display = type.display_window;
    if (std::uint64_t(display.width()) * std::uint64_t(display.height()) > UINT32_MAX)
        throw Error(file.path().string(), type.name(),
                    fmt::format("a display window of {}x{} pixels: COCO's runs count at most 2^32 - 1", display.width(),
                                display.height()));
    const LabelMap labels = compute_labels(file, type, options.selected, std::nullopt, threads);
    FrameAnnotations out;
    out.display = labels.window;
    out.width = labels.window.width();
    out.height = labels.window.height();
    std::vector<CocoRle> masks = coco_rle_of_labels(labels.labels.data(), out.width, out.height,
                                                    std::uint32_t(labels.table.size() + 1));
    const Manifest* manifest = type.manifest.get();
    std::vector<std::pair<Id, std::string>> named;
    std::vector<std::size_t> kept;  // label table indices of the instances big enough
    for (std::size_t k = 0; k < labels.table.size(); ++k) {
        const LabelMap::Label& label = labels.table[k];
        if (label.pixels < std::max<std::uint64_t>(options.min_area, 1)) {
            ++out.too_small;
            continue;
        }
        const std::vector<std::string_view> names = manifest ? manifest->names_for(label.id) : std::vector<std::string_view>{};
        named.emplace_back(label.id, names.empty() ? id_to_hex(label.id) : std::string(names.front()));
        kept.push_back(k);
    }
    const CategoryMap one;
    const std::vector<std::optional<std::string>> categories =
        (options.categories ? *options.categories : one).categorise(named, manifest);
    for (std::size_t i = 0; i < kept.size(); ++i) {
        if (!categories[i]) {
            ++out.uncategorised;
            continue;
        }
        DatasetInstance instance;
        instance.id = named[i].first;
        instance.name = std::move(named[i].second);
        instance.category = *categories[i];
        instance.mask = std::move(masks[kept[i] + 1]);  // label k + 1 is table[k]
        instance.coverage = labels.table[kept[i]].coverage;
        out.instances.push_back(std::move(instance));
    }
    return out;
}

}  // namespace cryptomatte
