#include "near_names.h"

#include <cryptomatte/error.h>

#include <algorithm>
#include <string>
#include <vector>

namespace cryptomatte {

std::size_t edit_distance(std::string_view a, std::string_view b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diagonal = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t above = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
            diagonal = above;
        }
    }
    return row[b.size()];
}

bool a_typo_away(std::string_view a, std::string_view b) {
    const std::size_t limit = std::min<std::size_t>(2, std::max(a.size(), b.size()) / 3);
    // Lengths further apart than the limit cannot be within it: most names are skipped so.
    const std::size_t apart = a.size() > b.size() ? a.size() - b.size() : b.size() - a.size();
    return apart <= limit && edit_distance(a, b) <= limit;
}

std::vector<std::string> similar_names(std::string_view wanted, const std::vector<std::string>& candidates) {
    std::vector<std::string> out;
    for (const std::string& c : candidates)
        if (a_typo_away(wanted, c)) out.push_back(c);
    return out;
}

std::string or_list(const std::vector<std::string>& names) {
    std::string out;
    for (std::size_t i = 0; i < names.size(); ++i)
        out += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
    return out;
}

}  // namespace cryptomatte
