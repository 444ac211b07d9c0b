// Internal: "did you mean" for names a person typed, shared by type lookup (type_name.cpp) and
// matte lists (matte_list.cpp).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace cryptomatte::detail {

// Levenshtein distance, in bytes.
std::size_t edit_distance(std::string_view a, std::string_view b);

// A typo or two, never most of the word: within min(2, longer / 3) edits.
bool a_typo_away(std::string_view a, std::string_view b);

// "a", "a or b", "a, b or c".
std::string or_list(const std::vector<std::string>& names);

}  // namespace cryptomatte::detail
