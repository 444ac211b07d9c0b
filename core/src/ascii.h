// Internal: ASCII character classes, independent of the locale (std::isdigit is not).
#pragma once

namespace cryptomatte::detail {

inline bool is_ascii_digit(char c) noexcept { return c >= '0' && c <= '9'; }

}  // namespace cryptomatte::detail
