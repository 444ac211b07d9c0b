// Internal: manifest text for messages and the parser: names and values are user data of any
// length, so messages show a readable prefix.
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>
#include <string_view>

namespace cryptomatte::detail {

// Names and values are user data of any length; messages show a readable prefix.
inline constexpr std::size_t kMaxShownBytes = 80;
inline constexpr std::size_t kMaxShownTokenBytes = 40;
inline constexpr std::string_view kSpace = " \t\r\n";

inline std::string_view trim(std::string_view text) {
    const std::size_t first = text.find_first_not_of(kSpace);
    if (first == std::string_view::npos) return {};
    return text.substr(first, text.find_last_not_of(kSpace) - first + 1);
}

inline std::size_t skip_space(std::string_view text, std::size_t i) {
    while (i < text.size() && kSpace.find(text[i]) != std::string_view::npos) ++i;
    return i;
}

inline bool is_utf8_continuation(char c) { return (static_cast<unsigned char>(c) & 0xc0) == 0x80; }

// A JSON string literal of `text` for messages, cut at a character boundary when long.
inline std::string as_literal(std::string_view text) {
    const bool cut = text.size() > kMaxShownBytes;
    if (cut) {
        std::size_t n = kMaxShownBytes;
        while (n > 0 && is_utf8_continuation(text[n])) --n;
        text = text.substr(0, n);
    }
    return nlohmann::json(text).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + (cut ? "..." : "");
}

// nlohmann's message without its "[json.exception...] parse error at line, column: "
// prefix (we give our own position), and with the "last read" token shortened to its
// end, which can otherwise be an entire unterminated name.
inline std::string short_parse_reason(const std::string& what) {
    std::string reason = what;
    const std::size_t column = reason.find("column ");
    const std::size_t colon = reason.find(": ", column == std::string::npos ? 0 : column);
    if (colon != std::string::npos) reason.erase(0, colon + 2);

    constexpr std::string_view kLastRead = "; last read: '";
    const std::size_t start = reason.find(kLastRead);
    if (start == std::string::npos) return reason;
    const std::size_t token = start + kLastRead.size();
    std::size_t end = reason.rfind("'; expected ");
    if (end == std::string::npos || end < token) end = reason.size() - 1;
    if (end - token > kMaxShownTokenBytes) {
        std::size_t keep = end - kMaxShownTokenBytes;
        while (keep < end && is_utf8_continuation(reason[keep])) ++keep;
        reason.replace(token, keep - token, "...");
    }
    return reason;
}

}  // namespace cryptomatte::detail
