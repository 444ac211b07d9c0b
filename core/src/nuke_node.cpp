#include <cryptomatte/matte_list.h>

#include <fmt/format.h>

namespace cryptomatte {

std::string nuke_quoted(std::string_view text) {
    std::string out = "\"";
    for (const char c : text) {
        switch (c) {
            case '\\':
            case '"':
            case '[':
            case ']':
            case '$':
            case '{':
            case '}': out += '\\'; out += c; break;
            case '\n': out += "\\n"; break;
            case '\t': out += "\\t"; break;
            default: out += c;
        }
    }
    return out + "\"";
}

std::string nuke_cryptomatte_node(std::string_view layer, std::string_view matte_list) {
    return fmt::format(
        "set cut_paste_input [stack 0]\n"
        "push $cut_paste_input\n"
        "Cryptomatte {{\n"
        " cryptoLayer {}\n"
        " cryptoLayerLock true\n"
        " matteList {}\n"
        " selected true\n"
        "}}\n",
        nuke_quoted(layer), nuke_quoted(matte_list));
}

}  // namespace cryptomatte
