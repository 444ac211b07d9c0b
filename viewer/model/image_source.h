// What the viewer opens: one file, or a sequence (shot.####.exr, shot.%04d.exr): every frame
// from the first to the last found on disk, the missing ones among them marked, so the slider
// shows the gaps instead of skipping them. A file named like a frame of a sequence whose other
// frames are on disk opens as that sequence, at that frame, so File > Open on shot.1005.exr
// gets a frame slider.
#pragma once

#include <cryptomatte/sequence.h>

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace cryptomatte::viewer {

struct ImageSource {
    std::string text;  // as given, for the title, the recent-files list and messages
    SequencePattern pattern;
    std::vector<SequenceFrame> frames;  // one item without a frame number for a single file
    std::vector<bool> missing;          // per frame: not on disk (a gap in the sequence)
    std::size_t initial = 0;  // the frame to show first

    bool is_sequence() const noexcept { return pattern.is_sequence(); }
    bool is_missing(std::size_t index) const noexcept { return index < missing.size() && missing[index]; }
    std::size_t missing_count() const noexcept;
    // "1001-1010" for a sequence, "" for a single file.
    std::string range_text() const;

    // Throws cryptomatte::Error for a bad pattern or a sequence with no frame on disk. A
    // missing single file is not an error here: loading it reports that.
    static ImageSource open(std::string_view text);

    // "shot.1005.exr" or "shot.1005.exr (frame 1005, 5 of 10)".
    std::string label(std::size_t index) const;
};

}  // namespace cryptomatte::viewer
