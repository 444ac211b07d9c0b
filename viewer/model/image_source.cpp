#include "model/image_source.h"

#include <cryptomatte/error.h>

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace fs = std::filesystem;

namespace cryptomatte::viewer {

namespace {

// "shot.1005.exr" -> "shot.####.exr": the last digit run of the name that sits between a
// '.' or '_' and the extension's '.'. Empty when the name has none.
std::string frame_pattern_for(const fs::path& path) {
    const std::string name = path.filename().string();
    if (name.find_first_of("#%") != std::string::npos) return {};
    const auto dot = name.rfind('.');
    if (dot == std::string::npos || dot == 0) return {};
    std::size_t begin = dot;
    while (begin > 0 && std::isdigit(static_cast<unsigned char>(name[begin - 1]))) --begin;
    if (begin == dot || begin == 0 || (name[begin - 1] != '.' && name[begin - 1] != '_')) return {};
    const std::string pattern =
        name.substr(0, begin) + std::string(dot - begin, '#') + name.substr(dot);
    return (path.parent_path() / pattern).string();
}

// Every frame from the first to the last of `found`, and which of them are not on disk.
void fill_range(ImageSource& source, const FrameRange& found) {
    const int first = found.frames().front(), last = found.frames().back();
    std::vector<int> all;
    for (int f = first; f <= last; ++f) all.push_back(f);
    source.frames = sequence_frames(source.pattern, FrameRange::of(all));
    source.missing.assign(source.frames.size(), true);
    for (int f : found.frames()) source.missing[static_cast<std::size_t>(f - first)] = false;
}

}  // namespace

std::size_t ImageSource::missing_count() const noexcept {
    return static_cast<std::size_t>(std::count(missing.begin(), missing.end(), true));
}

std::string ImageSource::range_text() const {
    if (!is_sequence() || frames.empty()) return {};
    return fmt::format("{}-{}", *frames.front().frame, *frames.back().frame);
}

ImageSource ImageSource::open(std::string_view text) {
    ImageSource source;
    source.text = std::string(text);
    source.pattern = SequencePattern::for_input(text);
    if (source.pattern.is_sequence()) {
        fill_range(source, discover_frames(source.pattern));
        return source;
    }
    source.frames = sequence_frames(source.pattern);  // the one file
    source.missing.assign(1, false);

    const fs::path path(source.text);
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) return source;
    const std::string pattern_text = frame_pattern_for(path);
    if (pattern_text.empty()) return source;
    try {
        SequencePattern pattern = SequencePattern::parse(pattern_text);
        const FrameRange range = discover_frames(pattern);
        if (range.size() < 2) return source;
        const auto frame = pattern.match(path.filename().string());
        if (!frame) return source;
        ImageSource sequence;
        sequence.text = pattern_text;
        sequence.pattern = std::move(pattern);
        fill_range(sequence, range);
        const auto it = std::find_if(sequence.frames.begin(), sequence.frames.end(),
                                     [&](const SequenceFrame& f) { return f.frame == frame; });
        if (it == sequence.frames.end()) return source;
        sequence.initial = static_cast<std::size_t>(it - sequence.frames.begin());
        return sequence;
    } catch (const Error&) {
        // Not a sequence after all (a folder that cannot be listed, odd digits): one file.
    }
    return source;
}

std::string ImageSource::label(std::size_t index) const {
    if (index >= frames.size()) return text;
    const std::string name = frames[index].path.filename().string();
    if (!is_sequence()) return name;
    return fmt::format("{} (frame {} of {}{})", name, *frames[index].frame, range_text(),
                       is_missing(index) ? ", missing" : "");
}

}  // namespace cryptomatte::viewer
