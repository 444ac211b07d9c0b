// Typo distance, for "did you mean" (similar_names in error.h) and the loose matching of type and
// manifest names.
#pragma once

#include <cstddef>
#include <string_view>

namespace cryptomatte {

// Levenshtein distance, in bytes.
std::size_t edit_distance(std::string_view a, std::string_view b);

// A typo or two, never most of the word: within min(2, longer / 3) edits.
bool a_typo_away(std::string_view a, std::string_view b);

}  // namespace cryptomatte
