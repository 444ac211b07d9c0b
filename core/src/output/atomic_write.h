// Internal: every output goes to a hidden temporary sibling first and is renamed into place,
// so a failure never leaves a half-written file under the name a person asked for.
#pragma once

#include <fmt/format.h>

#include <atomic>
#include <filesystem>
#include <string>
#include <utility>
#include <unistd.h>

namespace cryptomatte::detail {

// Remembers a temporary for remove_unfinished_outputs_on_signals() (interrupt.h).
void note_temporary(const std::filesystem::path& temporary) noexcept;

// A hidden sibling with the same extension, so writers that pick the format by extension
// (OpenImageIO) still pick the right one. Unique per process and call; an interrupted process
// removes it (interrupt.h).
inline std::filesystem::path temporary_sibling(const std::filesystem::path& target) {
    static std::atomic<unsigned> counter{0};
    // A stem cut short keeps the name within the 255 bytes file systems hold, where the target fits.
    const std::string stem = target.stem().string().substr(0, 200);
    const std::filesystem::path name =
        fmt::format(".{}.tmp{}-{}{}", stem, ::getpid(), counter++, target.extension().string());
    std::filesystem::path temporary = target.parent_path() / name;
    note_temporary(temporary);
    return temporary;
}

// `text` (a writer library's message) with the temporary's name replaced by the target's:
// the temporary is an implementation detail nobody asked for.
inline std::string hide_temporary(std::string text, const std::filesystem::path& temporary,
                                  const std::filesystem::path& target) {
    const std::pair<std::string, std::string> names[] = {
        {temporary.string(), target.string()},
        {temporary.filename().string(), target.filename().string()}};
    for (const auto& [from, to] : names)
        for (auto at = text.find(from); !from.empty() && at != std::string::npos;
             at = text.find(from, at + to.size()))
            text.replace(at, from.size(), to);
    return text;
}

}  // namespace cryptomatte::detail
