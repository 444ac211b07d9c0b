// Sidecar manifests: where a manif_file may point (the security checks), and reading one.
#include <cryptomatte/manifest.h>

#include "manifest/manifest_text.h"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <memory>
#include <system_error>

namespace cryptomatte {

namespace fs = std::filesystem;
using detail::as_literal;

namespace {

constexpr std::uintmax_t kMaxSidecarBytes = std::uintmax_t(1) << 30;

}  // namespace

fs::path resolve_sidecar_path(const fs::path& exr_path, std::string_view manif_file,
                              const std::string& type) {
    const std::string file = exr_path.string();
    const auto refuse = [&](std::string_view why) {
        return Error(file, type, fmt::format("sidecar manifest path {} {}; refused",
                                              as_literal(manif_file), why));
    };
    if (manif_file.empty()) throw Error(file, type, "sidecar manifest path is empty; refused");
    if (manif_file.find('\0') != std::string_view::npos) throw refuse("contains a NUL byte");

    // Windows writers use backslashes; read them as separators for the checks and the path.
    std::string relative(manif_file);
    std::replace(relative.begin(), relative.end(), '\\', '/');
    const bool drive = relative.size() >= 2 && relative[1] == ':' &&
                       ((relative[0] >= 'A' && relative[0] <= 'Z') ||
                        (relative[0] >= 'a' && relative[0] <= 'z'));
    if (relative.front() == '/' || drive) throw refuse("is absolute");
    for (std::size_t start = 0; start <= relative.size();) {
        const std::size_t end = std::min(relative.find('/', start), relative.size());
        if (std::string_view(relative).substr(start, end - start) == "..")
            throw refuse("leaves the image's folder");
        start = end + 1;
    }

    const fs::path folder = exr_path.has_parent_path() ? exr_path.parent_path() : fs::path(".");
    std::error_code ec;
    const fs::path real_folder = fs::weakly_canonical(folder, ec);
    if (ec) throw Error(file, type, "cannot resolve the image's folder: " + ec.message());
    const fs::path target = fs::weakly_canonical(folder / relative, ec);
    if (ec) throw refuse("cannot be resolved (" + ec.message() + ")");
    // A symlink on the way can still lead out; compare the real locations.
    const fs::path inside = target.lexically_relative(real_folder);
    if (inside.empty() || *inside.begin() == "..")
        throw refuse("leads out of the image's folder through a symlink");
    return target;
}

Manifest load_sidecar_manifest(const fs::path& sidecar, const std::string& type, Warnings* warnings,
                               int threads) {
    const std::string file = sidecar.string();
    const auto fail = [&](const std::string& reason) { return Error(file, type, reason); };
    const auto os_error = [&](int code) {
        return fail("cannot read sidecar manifest: " + std::generic_category().message(code));
    };

    std::error_code ec;
    const fs::file_status status = fs::status(sidecar, ec);
    if (ec) throw fail("cannot read sidecar manifest: " + ec.message());
    if (fs::is_directory(status)) throw fail("sidecar manifest is a directory, not a file");
    // A FIFO or device could block or never end.
    if (!fs::is_regular_file(status)) throw fail("sidecar manifest is not a regular file");
    const std::uintmax_t size = fs::file_size(sidecar, ec);
    if (ec) throw fail("cannot read sidecar manifest: " + ec.message());
    if (size > kMaxSidecarBytes)
        throw fail(fmt::format("sidecar manifest is {} bytes, over the 1 GiB limit; refused",
                               size));

    const std::unique_ptr<std::FILE, int (*)(std::FILE*)> in(std::fopen(file.c_str(), "rb"),
                                                             &std::fclose);
    if (!in) throw os_error(errno);
    // Not zero-filled first, which would touch every page of a large sidecar twice.
    const auto text = std::make_unique_for_overwrite<char[]>(static_cast<std::size_t>(size));
    // A file that shrank meanwhile gives fewer bytes; one that grew is read up to `size`.
    const std::size_t read = std::fread(text.get(), 1, static_cast<std::size_t>(size), in.get());
    if (std::ferror(in.get())) throw os_error(errno);
    return Manifest::parse(std::string_view(text.get(), read), file, type, warnings, threads);
}

}  // namespace cryptomatte
