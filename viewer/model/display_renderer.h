// The model as the canvas shows it, for one view mode and display transform, redoing only
// what changed: the beauty's conversion is kept while only the selection changes, and each
// band of a progressive load is converted once.
#pragma once

#include "model/display_image.h"
#include "model/image_model.h"
#include "model/view_mode.h"

#include <list>
#include <memory>
#include <string>

namespace cryptomatte::viewer {

class DisplayRenderer {
public:
    // The image for `mode`. Beauty and Highlight fall back to the preview colours while the
    // frame has no beauty (still loading, or a file of ranks only); effective_mode() says
    // what was drawn. While a large file loads, the bands decoded so far. The image is
    // shared with the canvas; later calls may update it in place (new bands) or replace it.
    std::shared_ptr<const DisplayImage> render(const ImageModel& model, ViewMode mode,
                                               const DisplayTransform& transform);
    ViewMode effective_mode() const noexcept { return effective_; }
    // Forget every cache, e.g. after replacing the DisplayTransform object.
    void clear();

private:
    struct Key {
        int what = -1;  // the effective mode, or -2 for the bands
        unsigned frame = 0;  // the frame revision; for the bands, the request
        unsigned selection = 0;
        unsigned transform = 0;
        friend bool operator==(const Key&, const Key&) = default;
    };

    void render_bands(const ImageModel& model, const DisplayTransform& transform);
    // The model's beauty through `transform`, converted once per frame, layer and transform:
    // playing a cached sequence in Beauty or Highlight converts each frame's beauty once, not
    // once per loop (the conversion is the larger part of a 1080p Highlight frame).
    const DisplayImage& converted_beauty(const ImageModel& model, const DisplayTransform& transform);

    struct ConvertedBeauty {
        std::weak_ptr<const Frame> frame;  // never keeps a frame alive
        std::string layer;
        unsigned transform = 0;
        DisplayImage image;
    };
    // At most this many bytes of converted beauties: 32 frames at 1080p.
    static constexpr std::size_t kConvertedBeautyBytes = std::size_t(256) << 20;

    std::shared_ptr<DisplayImage> image_;
    Key key_;
    std::list<ConvertedBeauty> beauties_;  // the most recently used first
    std::size_t bands_drawn_ = 0;
    ViewMode effective_ = ViewMode::Beauty;
};

}  // namespace cryptomatte::viewer
