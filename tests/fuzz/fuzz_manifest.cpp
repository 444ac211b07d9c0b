// libFuzzer target: Manifest::parse on arbitrary text. Anything but a cryptomatte::Error is
// a crash; a manifest that parses must survive to_json() and parse back to the same entries.
#include <cryptomatte/manifest.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

namespace {

[[noreturn]] void fail(const char* what) {
    std::fprintf(stderr, "fuzz_manifest: %s\n", what);
    std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace cryptomatte;
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    Manifest manifest;
    try {
        Warnings warnings;
        manifest = Manifest::parse(text, "fuzz.exr", "CryptoObject", &warnings);
    } catch (const Error&) {
        return 0;
    }
    for (const ManifestEntry& entry : manifest.entries()) {
        if (!manifest.find(entry.name)) fail("a parsed name cannot be found");
        if (!manifest.contains(entry.id)) fail("a parsed ID cannot be found");
    }
    (void)manifest.collisions();
    Manifest again;
    try {
        again = Manifest::parse(manifest.to_json(), "fuzz.exr", "CryptoObject");
    } catch (const Error& e) {
        std::fprintf(stderr, "%s\n", e.what());
        fail("to_json() does not parse back");
    }
    if (again.size() != manifest.size()) fail("to_json() parses back to a different size");
    for (std::size_t i = 0; i < again.size(); ++i)
        if (again.entries()[i].name != manifest.entries()[i].name ||
            again.entries()[i].id != manifest.entries()[i].id)
            fail("to_json() parses back to different entries");
    return 0;
}
