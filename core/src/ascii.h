// Internal: ASCII character classes, independent of the locale (std::isdigit is not).
#pragma once

#include <string>
#include <string_view>

namespace cryptomatte::detail {

inline bool is_ascii_digit(char c) noexcept { return c >= '0' && c <= '9'; }

// A-Z as a-z; every other byte (UTF-8 included) as it is.
inline std::string ascii_lower(std::string_view text) {
    std::string out(text);
    for (char& c : out)
        if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    return out;
}

}  // namespace cryptomatte::detail
