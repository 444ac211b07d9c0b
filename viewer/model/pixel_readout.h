// What lies under the cursor: every rank at one pixel with its names, hex ID and coverage,
// the beauty's channels and the selection's matte. Made by ImageModel from the ranks in
// memory and the manifest's ID index, so hovering never reads the file.
#pragma once

#include <cryptomatte/id.h>
#include <cryptomatte/pick.h>

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace cryptomatte::viewer {

// A rank's names joined by " | ", "<float>" when unnamed, "(background)" for ID 0.
std::string rank_label(const RankSample& rank);

struct PixelReadout {
    int x = 0;  // display coordinates, top-down
    int y = 0;
    bool inside_display = false;
    bool inside_data = false;
    bool decoded = false;  // false while the ranks of a large file are still loading
    std::vector<RankSample> ranks;  // every rank, as stored (core's pick)
    std::vector<std::pair<std::string, float>> channels;  // R, G, B, A when present
    std::optional<float> matte;

    // One line per item:
    //   pixel (600, 389)
    //   R 0.4120  G 0.3800  B 0.3610  A 1.0000
    //   matte 1.0000
    //   rank 0  3ae0c3a6  1.0000  has_*_asterisk
    // `fit_name(prefix, name)` gives a name as shown after `prefix` on its line (a window
    // elides long names to its width); names are whole without it. IDs, coverages, <float>
    // IDs and (background) are never cut.
    using FitName = std::function<std::string(const std::string& prefix, const std::string& name)>;
    std::string text(const FitName& fit_name = {}) const;
};

}  // namespace cryptomatte::viewer
