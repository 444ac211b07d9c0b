#include "model/display_renderer.h"

namespace cryptomatte::viewer {

void DisplayRenderer::clear() {
    image_.reset();
    key_ = {};
    beauty_ = {};
    beauty_key_ = {};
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

    // The beauty does not depend on the selection.
    const unsigned selection = effective_ == ViewMode::Beauty ? 0 : model.selection_revision();
    const Key key{static_cast<int>(effective_), model.frame_revision(), selection,
                  transform.revision()};
    if (image_ && key == key_) return image_;

    DisplayImage image;
    switch (effective_) {
        case ViewMode::Beauty: image = to_display(model.frame()->image, transform, model.beauty()->rgb); break;
        case ViewMode::Colors:
            image = to_display(model.preview(PreviewMode::Colors), transform);
            break;
        case ViewMode::Edges:
            image = to_display(model.preview(PreviewMode::Edges), transform);
            break;
        case ViewMode::Matte: image = to_display(model.matte(), transform); break;
        case ViewMode::Highlight: {
            const Key beauty_key{static_cast<int>(ViewMode::Beauty), model.frame_revision(), 0,
                                 transform.revision()};
            if (beauty_key != beauty_key_ || beauty_.empty()) {
                beauty_ = to_display(model.frame()->image, transform, model.beauty()->rgb);
                beauty_key_ = beauty_key;
            }
            image = tinted(beauty_, model.matte());
            break;
        }
        case ViewMode::Outline:
            image = outlined(to_display(model.preview(PreviewMode::Colors, false), transform), model.matte());
            break;
    }
    image_ = std::make_shared<DisplayImage>(std::move(image));
    key_ = key;
    return image_;
}

}  // namespace cryptomatte::viewer
