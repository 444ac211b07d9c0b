// libFuzzer target: the matte-list grammar. A list that parses must format() to text that
// parses back to equal entries; wildcards and resolution must not crash or hang.
#include <cryptomatte/matte_list.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace cryptomatte;
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    MatteList list;
    try {
        list = MatteList::parse(text);
    } catch (const Error&) {
        return 0;
    }
    const std::string formatted = list.format();
    MatteList again;
    try {
        again = MatteList::parse(formatted);
    } catch (const Error& e) {
        std::fprintf(stderr, "fuzz_matte_list: format() gave %s, which does not parse: %s\n",
                     formatted.c_str(), e.what());
        std::abort();
    }
    if (again.entries() != list.entries()) {
        std::fprintf(stderr, "fuzz_matte_list: format() gave %s, which parses to other entries\n",
                     formatted.c_str());
        std::abort();
    }

    // Patterns against names made from the input itself, and resolution against a manifest
    // holding those names: bounded work, whatever the glob.
    Manifest manifest;
    for (const MatteEntry& entry : list.entries()) {
        if (entry.kind == MatteEntry::Kind::Pattern) (void)wildcard_match(entry.text, text);
        if (entry.kind != MatteEntry::Kind::Id && manifest.size() < 16)
            manifest.add(entry.text, id_from_name(entry.text));
        (void)wildcard_match(escape_wildcards(entry.text), entry.text);
    }
    Warnings warnings;
    (void)list.resolve(&manifest, &warnings);
    (void)list.expanded(manifest);
    return 0;
}
