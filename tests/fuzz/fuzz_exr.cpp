// libFuzzer target: an EXR from memory (CryptomatteFile::open_memory, through OpenEXR's
// stream interface): headers, metadata, layer discovery and manifests; then, for each
// usable type of a small image, a pick, a matte and the lint scan.
#include <cryptomatte/file.h>
#include <cryptomatte/lint.h>
#include <cryptomatte/matte.h>
#include <cryptomatte/pick.h>

#include <cstdint>
#include <string>

namespace {

// Bigger images are skipped so that every iteration stays fast.
constexpr long long kMaxFuzzPixels = 512 * 512;

long long pixels(const cryptomatte::Box& box) {
    return box.empty() ? 0 : static_cast<long long>(box.width()) * box.height();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace cryptomatte;
    // A folder that does not exist: sidecar manifests resolve against it and are missing.
    const char* name = "/nonexistent-cryptomatte-fuzz/input.exr";
    try {
        OpenOptions options;
        options.allow_half_ranks = (size & 1) != 0;
        const CryptomatteFile file =
            CryptomatteFile::open_memory(std::string(reinterpret_cast<const char*>(data), size), name, options);
        bool small = true;
        for (const CryptomatteType& type : file.types())
            small &= pixels(type.data_window) <= kMaxFuzzPixels && pixels(type.display_window) <= kMaxFuzzPixels;
        if (!small) return 0;
        for (const CryptomatteType& type : file.types()) {
            if (!type.usable()) continue;
            try {
                const Box& d = type.data_window;
                (void)pick(file, type, d.xmin + d.width() / 2, d.ymin + d.height() / 2);
                IdSet ids;
                for (const ManifestEntry& entry : type.manifest->entries()) ids.insert(entry.id);
                ids.insert(0);
                (void)compute_matte(file, type, ids, {}, std::nullopt, 1);
            } catch (const Error&) {
            }
        }
        (void)lint_file(file, {}, 1);
    } catch (const Error&) {
    }
    return 0;
}
