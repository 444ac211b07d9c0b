#include <cryptomatte/render/names.h>

namespace cryptomatte::render {

namespace {

// The (namespace, rest) split: a Maya namespace ends at the first ':'; otherwise a path
// (Houdini, C4D, USD) ends at the last '/'. No namespace gives an empty one.
std::pair<std::string_view, std::string_view> split(std::string_view full) {
    if (const auto colon = full.find(':'); colon != std::string_view::npos)
        return {full.substr(0, colon), full.substr(colon + 1)};
    if (const auto slash = full.rfind('/'); slash != std::string_view::npos)
        return {full.substr(0, slash), full.substr(slash + 1)};
    return {{}, full};
}

}  // namespace

std::string object_name(std::string_view full_name) { return std::string(split(full_name).second); }

std::string asset_name(std::string_view full_name) {
    const std::string_view ns = split(full_name).first;
    return ns.empty() ? std::string("default") : std::string(ns);
}

std::string material_name(std::string_view full_name) {
    std::string_view name = full_name;
    // "/hier/mat|surface": the shading node after '|' and the path before the last '/' go.
    if (const auto bar = name.find('|'); bar != std::string_view::npos) name = name.substr(0, bar);
    if (const auto slash = name.rfind('/'); slash != std::string_view::npos)
        name = name.substr(slash + 1);
    if (const auto colon = name.find(':'); colon != std::string_view::npos)
        name = name.substr(colon + 1);
    return std::string(name);
}

std::string name_for(NameRule rule, std::string_view object, std::string_view material) {
    switch (rule) {
        case NameRule::Object: return object_name(object);
        case NameRule::Asset: return asset_name(object);
        case NameRule::Material: return material_name(material);
    }
    return {};
}

}  // namespace cryptomatte::render
