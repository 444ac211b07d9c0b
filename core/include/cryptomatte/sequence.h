// Image sequences: a frame pattern (shot.####.exr, shot.%04d.exr), frame ranges
// (1001-1100x2,1200), the frames found on disk, and output paths per frame.
// The rules are documented in docs/sequences.md.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace cryptomatte {

class SequencePattern {
public:
    // Padding is bounded so a frame always fits an int and a typo like %099d is caught.
    static constexpr int kMaxPadding = 10;

    // One frame token in the file name: a run of N '#' (N digits, zero padded; '#' alone
    // is unpadded) or printf's %d / %0Nd. "%%" is a literal '%'; '@' is literal. Text
    // without a token is a single file. Throws Error("sequence pattern: <reason> in
    // \"<text>\" at column N") for two tokens, a token in the folder part, an unknown or
    // unfinished '%' token (%q, %4d, %s, a trailing %), or more than kMaxPadding digits.
    static SequencePattern parse(std::string_view text);

    // For inputs: a path naming an existing file is that file, taken literally, even if
    // it holds '#' or '%' (take#2.exr); anything else is parse()d.
    static SequencePattern for_input(std::string_view text);

    // Exactly this path, never a sequence.
    static SequencePattern literal(std::filesystem::path path);

    bool is_sequence() const noexcept { return padding_ > 0; }
    // The text as given (for messages).
    const std::string& text() const noexcept { return text_; }
    // Everything before and after the token; for a single file, prefix() is the path.
    const std::string& prefix() const noexcept { return prefix_; }
    const std::string& suffix() const noexcept { return suffix_; }
    // Minimum digit count, as printf's width (a minus sign counts); 0 for a single file.
    int padding() const noexcept { return padding_; }

    // prefix + frame zero padded to padding() + suffix: 7 -> "0007", -1 -> "-001". A
    // single file gives its path for every frame.
    std::filesystem::path path_for(int frame) const;

    // The frame `file_name` (a name, no folder) is for: the prefix's file-name part,
    // an optional '-', digits, the suffix, and the digits exactly as path_for() writes
    // them, so "shot.01002.exr" is not frame 1002 of shot.####.exr.
    std::optional<int> match(std::string_view file_name) const;

    // The folder the frames live in ("" for the current folder).
    std::filesystem::path folder() const;

private:
    std::string text_;
    std::string prefix_;
    std::string suffix_;
    int padding_ = 0;
};

// Frame lists: comma separated items, each a frame ("1001"), a range ("1001-1100") or a
// stepped range ("1001-1100x2": 1001, 1003, ... up to 1100). Frames may be negative
// ("-5--1"); spaces around items are ignored.
class FrameRange {
public:
    // Refuses absurd input before allocating anything.
    static constexpr long long kMaxFrames = 1'000'000;

    // Throws Error("frame range: <reason> in \"<item>\" at column N") for a bad number, a
    // descending range (1100-1001), a step that is not positive or without a range, an
    // empty item (quoting the whole text), a number outside int, or more than kMaxFrames
    // frames (counted per item before de-duplication).
    static FrameRange parse(std::string_view text);

    // The given frames, sorted and de-duplicated.
    static FrameRange of(std::vector<int> frames);

    // Ascending, each frame once.
    const std::vector<int>& frames() const noexcept { return frames_; }
    std::size_t size() const noexcept { return frames_.size(); }
    bool empty() const noexcept { return frames_.empty(); }

    // Runs of consecutive frames, "1001-1005,1007,1010-1012"; "" when empty.
    std::string format() const;

private:
    std::vector<int> frames_;
};

// The frames of `pattern` on disk: every name in its folder that pattern.match()es, of
// any file type (a directory or a dangling link named like a frame is a frame, so it
// fails loudly when read instead of vanishing from the range), sorted. Throws Error
// (pattern text, "", reason) when the pattern is not a sequence, the folder cannot be
// listed, or no name matches.
FrameRange discover_frames(const SequencePattern& pattern);

// The frames missing between the first and the last of `found` (ascending, as discover_frames
// gives them), at the sequence's own step: the smallest gap between two frames when it occurs
// at least twice (a render on twos, 1001, 1003, 1005, has no gaps), else 1. {1004, 1050, 1051}
// for 1001-1003, 1005-1049, 1052-1100.
std::vector<int> missing_frames(const FrameRange& found);
// "2 frames missing in 1001-1004: 1002-1003", for `missing` = missing_frames(found).
std::string describe_missing_frames(const FrameRange& found, const std::vector<int>& missing);

// One input of a batch: a frame of a sequence, or a single file (no frame number).
struct SequenceFrame {
    std::optional<int> frame;
    std::filesystem::path path;

    friend bool operator==(const SequenceFrame&, const SequenceFrame&) = default;
};

// What a command runs over: `frames` of the sequence when given, else the frames on disk
// (discover_frames); a single file is one item without a frame number. Throws Error when
// `frames` is given for a single file. Frames that do not exist are kept: reading them
// fails per frame, like any other bad frame.
std::vector<SequenceFrame> sequence_frames(const SequencePattern& pattern,
                                           const std::optional<FrameRange>& frames = {});

// The code of the Error output_paths throws when the output's frame token does not fit the inputs.
inline constexpr std::string_view kFrameTokenMismatch = "frame-token";

// The output path of each input, in input order: output.path_for(frame). Throws Error
// (output text, "", reason) when `output` has no frame token but there are several
// inputs, or one but the input is a single file (code kFrameTokenMismatch: hosts call it a
// usage error), or when any output would be one of the inputs (any frame, compared after
// resolving links and "..").
std::vector<std::filesystem::path> output_paths(const SequencePattern& output,
                                                const std::vector<SequenceFrame>& inputs);

}  // namespace cryptomatte
