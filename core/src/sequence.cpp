#include <cryptomatte/error.h>
#include "ascii.h"
#include <cryptomatte/sequence.h>

#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <charconv>
#include <map>

namespace cryptomatte {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void pattern_error(std::string_view text, std::string_view what, std::size_t pos) {
    throw Error(fmt::format("sequence pattern: {} in \"{}\" at column {}", what, text, pos + 1));
}

[[noreturn]] void range_error(std::string_view item, std::string_view what, std::size_t pos) {
    throw Error(fmt::format("frame range: {} in \"{}\" at column {}", what, item, pos + 1));
}


}  // namespace

// ---------------------------------------------------------------------------------------
// SequencePattern

SequencePattern SequencePattern::parse(std::string_view text) {
    SequencePattern p;
    p.text_ = std::string(text);
    std::string literal;  // the text read so far, '%%' already unescaped
    std::optional<std::size_t> token_at;
    const std::size_t last_slash = text.rfind('/');
    auto found_token = [&](std::size_t pos, int width) {
        if (token_at) pattern_error(text, "more than one frame token", pos);
        if (last_slash != std::string_view::npos && pos < last_slash)
            pattern_error(text, "the frame token must be in the file name, not the folder", pos);
        token_at = pos;
        p.padding_ = std::max(width, 1);
        p.prefix_ = std::move(literal);
        literal.clear();
    };

    for (std::size_t i = 0; i < text.size();) {
        const char c = text[i];
        if (c == '#') {
            std::size_t end = i;
            while (end < text.size() && text[end] == '#') ++end;
            if (end - i > kMaxPadding)
                pattern_error(text, fmt::format("padding of {} digits is more than {}", end - i,
                                                kMaxPadding), i);
            found_token(i, static_cast<int>(end - i));
            i = end;
        } else if (c == '%') {
            if (i + 1 < text.size() && text[i + 1] == '%') {
                literal += '%';
                i += 2;
                continue;
            }
            // %d or %0Nd: printf's width counts a minus sign, as path_for() does.
            std::size_t j = i + 1;
            const bool zero = j < text.size() && text[j] == '0';
            if (zero) ++j;
            std::size_t digits_end = j;
            while (digits_end < text.size() && detail::is_ascii_digit(text[digits_end])) ++digits_end;
            if (digits_end >= text.size())
                pattern_error(text, "unfinished % token (use %% for a literal %)", i);
            if (text[digits_end] != 'd')
                pattern_error(text, fmt::format("unsupported token \"{}\" (use %d or %04d; %% "
                                                "for a literal %)",
                                                text.substr(i, digits_end - i + 1)), i);
            int width = 1;
            if (digits_end > j) {
                if (!zero)
                    pattern_error(text, fmt::format("space padding \"{}\" is not supported "
                                                    "(use %0{}d)",
                                                    text.substr(i, digits_end - i + 1),
                                                    text.substr(j, digits_end - j)), i);
                const std::string_view digits = text.substr(j, digits_end - j);
                const auto [ptr, ec] =
                    std::from_chars(digits.data(), digits.data() + digits.size(), width);
                if (ec != std::errc() || width > kMaxPadding)
                    pattern_error(text, fmt::format("padding of {} digits is more than {}",
                                                    digits, kMaxPadding), i);
            }
            found_token(i, width);
            i = digits_end + 1;
        } else {
            literal += c;
            ++i;
        }
    }
    if (token_at)
        p.suffix_ = std::move(literal);
    else
        p.prefix_ = std::move(literal);
    return p;
}

SequencePattern SequencePattern::for_input(std::string_view text) {
    std::error_code ec;
    if (fs::exists(fs::path(text), ec)) return literal(fs::path(text));
    return parse(text);
}

SequencePattern SequencePattern::literal(fs::path path) {
    SequencePattern p;
    p.text_ = path.string();
    p.prefix_ = path.string();
    return p;
}

fs::path SequencePattern::path_for(int frame) const {
    if (!is_sequence()) return prefix_;
    return fmt::format("{}{:0{}d}{}", prefix_, frame, padding_, suffix_);
}

std::optional<int> SequencePattern::match(std::string_view file_name) const {
    if (!is_sequence()) return std::nullopt;
    const std::string name_prefix = fs::path(prefix_).filename().string();
    if (file_name.size() <= name_prefix.size() + suffix_.size()) return std::nullopt;
    if (!file_name.starts_with(name_prefix) || !file_name.ends_with(suffix_)) return std::nullopt;
    const std::string_view digits = file_name.substr(
        name_prefix.size(), file_name.size() - name_prefix.size() - suffix_.size());
    // from_chars takes leading zeros and "-0"; the spelling check below refuses those.
    int frame = 0;
    const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), frame);
    if (ec != std::errc() || ptr != digits.data() + digits.size()) return std::nullopt;
    // Only the exact spelling path_for() writes: wrong padding is another sequence.
    if (fmt::format("{:0{}d}", frame, padding_) != digits) return std::nullopt;
    return frame;
}

fs::path SequencePattern::folder() const { return fs::path(prefix_).parent_path(); }

// ---------------------------------------------------------------------------------------
// FrameRange

namespace {

// Parses an int at `pos` of `item`, with an optional '-' when `signed_ok`.
int parse_frame_number(std::string_view item, std::size_t& pos, std::size_t column0,
                       bool signed_ok, std::string_view what) {
    const std::size_t start = pos;
    std::size_t end = pos;
    if (signed_ok && end < item.size() && item[end] == '-') ++end;
    const std::size_t digits = end;
    while (end < item.size() && detail::is_ascii_digit(item[end])) ++end;
    if (end == digits) {
        if (start < item.size())
            range_error(item, fmt::format("expected {} but found \"{}\"", what, item[start]),
                        column0 + start);
        range_error(item, fmt::format("expected {}", what), column0 + start);
    }
    int value = 0;
    const auto [ptr, ec] = std::from_chars(item.data() + start, item.data() + end, value);
    if (ec != std::errc())
        range_error(item, fmt::format("{} is out of range", item.substr(start, end - start)),
                    column0 + start);
    pos = end;
    return value;
}

}  // namespace

FrameRange FrameRange::parse(std::string_view text) {
    struct Item {
        long long first, last, step;
    };
    std::vector<Item> items;
    long long total = 0;

    std::size_t item_begin = 0;
    for (;;) {
        std::size_t item_end = text.find(',', item_begin);
        if (item_end == std::string_view::npos) item_end = text.size();
        std::size_t b = item_begin;
        std::size_t e = item_end;
        while (b < e && text[b] == ' ') ++b;
        while (e > b && text[e - 1] == ' ') --e;
        if (b == e) {
            if (text.find_first_not_of(' ') == std::string_view::npos)
                throw Error("frame range: no frames given");
            range_error(text, "empty item", item_begin);
        }
        const std::string_view item = text.substr(b, e - b);

        std::size_t pos = 0;
        const long long first = parse_frame_number(item, pos, b, true, "a frame number");
        long long last = first;
        long long step = 1;
        if (pos < item.size() && item[pos] == 'x')
            range_error(item, "a step needs a range (first-last)", b + pos);
        if (pos < item.size() && item[pos] == '-') {
            ++pos;
            last = parse_frame_number(item, pos, b, true, "the last frame");
            if (last < first) range_error(item, "the range ends before it starts", b);
            if (pos < item.size() && item[pos] == 'x') {
                ++pos;
                const std::size_t step_at = pos;
                if (pos < item.size() && item[pos] == '-')
                    range_error(item, "step must be positive", b + step_at);
                step = parse_frame_number(item, pos, b, false, "a step");
                if (step <= 0) range_error(item, "step must be positive", b + step_at);
            }
        }
        if (pos < item.size())
            range_error(item, fmt::format("unexpected \"{}\"", item[pos]), b + pos);

        total += (last - first) / step + 1;
        if (total > kMaxFrames)
            range_error(item, fmt::format("more than {} frames", kMaxFrames), b);
        items.push_back({first, last, step});

        if (item_end == text.size()) break;
        item_begin = item_end + 1;
    }

    std::vector<int> frames;
    frames.reserve(static_cast<std::size_t>(total));
    for (const Item& item : items)
        for (long long f = item.first; f <= item.last; f += item.step)
            frames.push_back(static_cast<int>(f));
    return of(std::move(frames));
}

FrameRange FrameRange::of(std::vector<int> frames) {
    std::sort(frames.begin(), frames.end());
    frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
    FrameRange range;
    range.frames_ = std::move(frames);
    return range;
}

std::string FrameRange::format() const {
    std::string out;
    for (std::size_t i = 0; i < frames_.size();) {
        std::size_t j = i;
        while (j + 1 < frames_.size() && frames_[j + 1] == frames_[j] + 1) ++j;
        if (!out.empty()) out += ',';
        out += j == i ? fmt::format("{}", frames_[i])
                      : fmt::format("{}-{}", frames_[i], frames_[j]);
        i = j + 1;
    }
    return out;
}

// ---------------------------------------------------------------------------------------
// Frames on disk, inputs and outputs

FrameRange discover_frames(const SequencePattern& pattern) {
    if (!pattern.is_sequence())
        throw Error(pattern.text(), {}, "not a sequence pattern (no #### or %04d frame token)");
    const fs::path folder = pattern.folder().empty() ? fs::path(".") : pattern.folder();
    std::error_code ec;
    fs::directory_iterator it(folder, ec);
    if (ec)
        throw Error(pattern.text(), {},
                    fmt::format("cannot list the folder {}: {}", folder.string(), ec.message()));
    std::vector<int> frames;
    for (; it != fs::directory_iterator(); it.increment(ec)) {
        if (ec)
            throw Error(pattern.text(), {}, fmt::format("cannot list the folder {}: {}",
                                                        folder.string(), ec.message()));
        if (const auto frame = pattern.match(it->path().filename().string()))
            frames.push_back(*frame);
    }
    if (frames.empty())
        throw Error(pattern.text(), {},
                    fmt::format("no frames found: no file in {} is named like {}",
                                folder.string(), pattern.path_for(1001).filename().string()));
    return FrameRange::of(std::move(frames));
}

std::vector<int> missing_frames(const FrameRange& found) {
    const std::vector<int>& f = found.frames();
    if (f.size() < 2) return {};
    // The smallest gap is the step when the sequence shows it twice (1001, 1003, 1005: on twos);
    // else frames are every frame.
    long long step = std::numeric_limits<long long>::max();
    for (std::size_t i = 1; i < f.size(); ++i) step = std::min(step, static_cast<long long>(f[i]) - f[i - 1]);
    std::size_t seen = 0;
    for (std::size_t i = 1; i < f.size(); ++i) seen += static_cast<long long>(f[i]) - f[i - 1] == step;
    if (seen < 2) step = 1;
    std::vector<int> missing;
    for (std::size_t i = 1; i < f.size(); ++i)
        for (long long frame = static_cast<long long>(f[i - 1]) + step; frame < f[i]; frame += step) {
            missing.push_back(static_cast<int>(frame));
            if (missing.size() >= static_cast<std::size_t>(FrameRange::kMaxFrames)) return missing;
        }
    return missing;
}

std::string describe_missing_frames(const FrameRange& found, const std::vector<int>& missing) {
    if (found.empty() || missing.empty()) return {};
    return fmt::format("{} frame{} missing in {}-{}: {}", missing.size(), missing.size() == 1 ? "" : "s",
                       found.frames().front(), found.frames().back(), FrameRange::of(missing).format());
}

std::vector<SequenceFrame> sequence_frames(const SequencePattern& pattern,
                                           const std::optional<FrameRange>& frames) {
    if (!pattern.is_sequence()) {
        if (frames)
            throw Error(pattern.text(), {},
                        "a frame range was given but the path has no #### or %04d frame token");
        return {SequenceFrame{std::nullopt, pattern.path_for(0)}};
    }
    const FrameRange range = frames ? *frames : discover_frames(pattern);
    std::vector<SequenceFrame> out;
    out.reserve(range.size());
    for (int frame : range.frames()) out.push_back({frame, pattern.path_for(frame)});
    return out;
}

namespace {

// The path with links and ".." resolved as far as it exists, for comparing outputs to inputs.
fs::path resolved(const fs::path& path) {
    // Absolute first, so a relative path whose folder does not exist yet still compares.
    std::error_code ec;
    const fs::path absolute = fs::absolute(path, ec).lexically_normal();
    fs::path out = fs::weakly_canonical(absolute, ec);
    return ec ? absolute : out;
}

}  // namespace

std::vector<fs::path> output_paths(const SequencePattern& output,
                                   const std::vector<SequenceFrame>& inputs) {
    if (!output.is_sequence() && inputs.size() > 1)
        throw Error(output.text(), {},
                    fmt::format("the output has no #### or %04d frame token, but there are {} "
                                "frames to write",
                                inputs.size()),
                    std::string(kFrameTokenMismatch));
    std::vector<fs::path> outputs;
    outputs.reserve(inputs.size());
    for (const SequenceFrame& input : inputs) {
        if (output.is_sequence() && !input.frame)
            throw Error(output.text(), {}, "the output has a frame token but the input is a single file",
                        std::string(kFrameTokenMismatch));
        outputs.push_back(output.path_for(input.frame.value_or(0)));
    }

    // Any frame, not only the same one: out.#0.exr for frame 1 is input frame 10 of out.#.exr,
    // and frames run in parallel.
    std::map<fs::path, std::size_t> input_index;
    for (std::size_t i = 0; i < inputs.size(); ++i)
        input_index.emplace(resolved(inputs[i].path), i);
    for (std::size_t i = 0; i < outputs.size(); ++i) {
        const auto hit = input_index.find(resolved(outputs[i]));
        if (hit == input_index.end()) continue;
        const SequenceFrame& input = inputs[hit->second];
        const std::string reason =
            input.frame ? fmt::format("the output of frame {} would overwrite the input of "
                                      "frame {}; choose another path",
                                      *inputs[i].frame, *input.frame)
                        : "the output would overwrite the input; choose another path";
        throw Error(outputs[i].string(), {}, reason);
    }
    return outputs;
}

}  // namespace cryptomatte
