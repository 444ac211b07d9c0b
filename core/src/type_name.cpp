#include "type_name.h"

#include "near_names.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>

namespace cryptomatte {

namespace {

// Lower case, without '_' and '.'.
std::string loose(std::string_view name) {
    std::string out;
    for (const char c : name)
        if (c != '_' && c != '.') out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return out;
}

// The name without a view-layer prefix: what follows the last '.'.
std::string_view without_view_layer(std::string_view name) {
    const auto dot = name.rfind('.');
    return dot == std::string_view::npos ? name : name.substr(dot + 1);
}

// The loose form without the "cryptomatte" or "crypto" every renderer puts first: Clarisse's
// cryptomatte_asset, Arnold's crypto_asset and Blender's CryptoAsset are all "asset".
std::string_view without_crypto(std::string_view loose_name) {
    for (std::string_view prefix : {"cryptomatte", "crypto"})
        if (loose_name.starts_with(prefix) && loose_name.size() > prefix.size()) return loose_name.substr(prefix.size());
    return loose_name;
}

bool loosely_equal(std::string_view a, std::string_view b) {
    const std::string la = loose(a), lb = loose(b);
    const std::string va = loose(without_view_layer(a)), vb = loose(without_view_layer(b));
    return la == lb || va == lb || la == vb || va == vb || without_crypto(va) == without_crypto(vb);
}

}  // namespace

std::optional<std::size_t> match_type_name(std::string_view wanted, const std::vector<std::string>& names,
                                           const std::string& file) {
    for (std::size_t i = 0; i < names.size(); ++i)
        if (names[i] == wanted) return i;
    std::vector<std::size_t> loose_matches;
    for (std::size_t i = 0; i < names.size(); ++i)
        if (loosely_equal(wanted, names[i])) loose_matches.push_back(i);
    if (loose_matches.empty()) return std::nullopt;
    if (loose_matches.size() == 1) return loose_matches.front();
    std::vector<std::string> candidates;
    for (const std::size_t i : loose_matches) candidates.push_back(names[i]);
    throw UnknownType(file, std::string(wanted),
                      fmt::format("matches several types: did you mean {}?", or_list(candidates)));
}

std::vector<std::string> similar_type_names(std::string_view wanted, const std::vector<std::string>& names) {
    const std::string w = loose(without_view_layer(wanted));
    std::vector<std::string> out;
    for (const std::string& name : names) {
        const std::string n = loose(without_view_layer(name));
        // A typo or two, never most of the word.
        if (a_typo_away(w, n)) out.push_back(name);
    }
    return out;
}

UnknownType no_such_type(const std::string& file, std::string_view wanted, const std::vector<std::string>& names,
                         const std::string& available) {
    const std::vector<std::string> similar = similar_type_names(wanted, names);
    if (!similar.empty())
        return UnknownType(file, std::string(wanted),
                           fmt::format("no such Cryptomatte type; did you mean {}?", or_list(similar)));
    return UnknownType(file, std::string(wanted), fmt::format("no such Cryptomatte type; available: {}", available));
}

}  // namespace cryptomatte
