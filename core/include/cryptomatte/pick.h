// Picking: every rank at one pixel, read without decoding the rest of the image.
#pragma once

#include <cryptomatte/file.h>
#include <cryptomatte/id.h>
#include <cryptomatte/manifest.h>
#include <cryptomatte/rank_image.h>

#include <string>
#include <vector>

namespace cryptomatte {

struct RankSample {
    int rank = 0;
    Id id = 0;
    float coverage = 0.0f;
    std::vector<std::string> names;  // from the manifest; several on a collision

    // ID 0 with coverage 0: a rank nothing was written to.
    bool empty() const noexcept { return id == kBackgroundId && coverage == 0.0f; }
};

struct PickResult {
    int x = 0;  // display coordinates, top-down
    int y = 0;
    bool inside_display_window = false;
    bool inside_data_window = false;
    std::vector<RankSample> ranks;  // every rank, as stored (empty outside the data window)
};

// Reads the one row that holds (x, y), display coordinates, top-down.
PickResult pick(const CryptomatteFile& file, const CryptomatteType& type, int x, int y);

// The same from ranks in memory and their manifest, reading nothing: for hosts that hold the
// ranks, as the viewer does while the cursor moves.
PickResult pick(const RankImage& ranks, const Manifest& manifest, int x, int y);

// Nuke counts rows from the bottom of the display window.
int nuke_to_display_y(const Box& display_window, int nuke_y) noexcept;

}  // namespace cryptomatte
