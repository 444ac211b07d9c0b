// "Did you mean": the names close to one a person typed, for a type (type_name.h), a manifest
// name (matte_list.h) or a command-line option (the CLI's usage errors).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace cryptomatte {

// Levenshtein distance, in bytes.
std::size_t edit_distance(std::string_view a, std::string_view b);

// A typo or two, never most of the word: within min(2, longer / 3) edits.
bool a_typo_away(std::string_view a, std::string_view b);

// Those of `candidates` a typo away from `wanted`, in their order.
std::vector<std::string> similar_names(std::string_view wanted, const std::vector<std::string>& candidates);

// "a", "a or b", "a, b or c".
std::string or_list(const std::vector<std::string>& names);

}  // namespace cryptomatte
