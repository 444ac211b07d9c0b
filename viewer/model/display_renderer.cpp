#include "model/display_renderer.h"

namespace cryptomatte::viewer {

void DisplayRenderer::clear() {
    image_.reset();
    key_ = {};
    beauties_.clear();
    bands_drawn_ = 0;
}

void DisplayRenderer::render_bands(const ImageModel& model, const DisplayTransform& transform) {
    // The same request and transform: only the new bands need drawing.
    const bool same_load = image_ && key_.what == -2 && key_.frame == model.expected() &&
                           key_.transform == transform.revision() &&
                           bands_drawn_ <= model.bands().size() &&
                           image_->display_window == model.display_window();
    if (!same_load) {
        image_ = std::make_shared<DisplayImage>(blank_display(model.display_window()));
        bands_drawn_ = 0;
        // Rows outside the data window hold nothing: black, but real.
        const Box data = model.data_window();
        const Box display = model.display_window();
        mark_rows_valid(*image_, display.ymin, data.ymin - 1);
        mark_rows_valid(*image_, data.ymax + 1, display.ymax);
    }
    // In place: the canvas shares this image and repaints the new rows.
    for (; bands_drawn_ < model.bands().size(); ++bands_drawn_)
        paste_rows(*image_, model.bands()[bands_drawn_], transform);
    key_ = Key{-2, static_cast<unsigned>(model.expected()), 0, transform.revision()};
}

const DisplayImage& DisplayRenderer::converted_beauty(const ImageModel& model, const DisplayTransform& transform) {
    const std::string& layer = model.beauty()->label();
    for (auto it = beauties_.begin(); it != beauties_.end(); ++it)
        if (it->frame.lock() == model.shared_frame() && it->layer == layer && it->transform == transform.revision()) {
            beauties_.splice(beauties_.begin(), beauties_, it);
            return beauties_.front().image;
        }
    beauties_.push_front({model.shared_frame(), layer, transform.revision(),
                          to_display(model.frame()->image, transform, model.beauty()->rgb)});
    // Forget the least recently used, and the ones of frames that are gone.
    std::size_t bytes = 0;
    for (auto it = beauties_.begin(); it != beauties_.end();) {
        const std::size_t size = it->image.pixels.size() * sizeof(std::uint32_t);
        if (it != beauties_.begin() && (it->frame.expired() || bytes + size > kConvertedBeautyBytes)) {
            it = beauties_.erase(it);
            continue;
        }
        bytes += size;
        ++it;
    }
    return beauties_.front().image;
}

std::shared_ptr<const DisplayImage> DisplayRenderer::render(const ImageModel& model, ViewMode mode,
                                                            const DisplayTransform& transform) {
    if (!model.frame()) {
        effective_ = ViewMode::Colors;
        if (model.bands().empty()) {
            clear();
            return nullptr;
        }
        render_bands(model, transform);
        return image_;
    }
    effective_ = mode;
    if ((mode == ViewMode::Beauty || mode == ViewMode::Highlight) && !model.has_beauty())
        effective_ = ViewMode::Colors;
    // A frame without ranks (their IDs were lost) has nothing but its beauty to show.
    if (model.complete() && !model.loaded_type() && model.has_beauty()) effective_ = ViewMode::Beauty;

    // The beauty does not depend on the selection.
    const unsigned selection = effective_ == ViewMode::Beauty ? 0 : model.selection_revision();
    const Key key{static_cast<int>(effective_), model.frame_revision(), selection,
                  transform.revision()};
    if (image_ && key == key_) return image_;

    DisplayImage image;
    switch (effective_) {
        case ViewMode::Beauty: image = converted_beauty(model, transform); break;
        case ViewMode::Colors:
            image = to_display(model.preview(PreviewMode::Colors), transform);
            break;
        case ViewMode::Edges:
            image = to_display(model.preview(PreviewMode::Edges), transform);
            break;
        case ViewMode::Matte: image = to_display(model.matte(), transform); break;
        case ViewMode::Highlight: image = tinted(converted_beauty(model, transform), model.matte()); break;
        case ViewMode::Outline:
            image = outlined(to_display(model.preview(PreviewMode::Colors, false), transform), model.matte());
            break;
    }
    image_ = std::make_shared<DisplayImage>(std::move(image));
    key_ = key;
    return image_;
}

}  // namespace cryptomatte::viewer
