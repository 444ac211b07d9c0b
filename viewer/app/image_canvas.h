// The canvas: draws a DisplayImage and owns the view transform (zoom and pan). It maps
// widget positions to image pixels and back, and shows the values under the cursor through
// a readout function the window provides. It knows nothing of Cryptomatte: a click is only
// reported, as picked(x, y, modifiers).
#pragma once

#include "model/display_image.h"

#include <QImage>
#include <QPointF>
#include <QWidget>

#include <functional>
#include <memory>
#include <optional>

namespace cryptomatte::viewer {

class ImageCanvas : public QWidget {
    Q_OBJECT

public:
    explicit ImageCanvas(QWidget* parent = nullptr);

    // Shown until replaced. While rows are missing (a large file loading), each valid run of
    // rows is stretched down over the missing rows below it, so the whole frame shows early.
    // The first image, and any image while fitting, is fitted to the widget.
    void set_image(std::shared_ptr<const DisplayImage> image);
    // Repaints after the shared image changed in place.
    void image_updated();
    bool has_image() const noexcept { return image_ != nullptr; }
    QImage image() const { return qimage_; }
    // Drawn over the image, pixel for pixel (a hovered node's pixels lit); null hides it.
    void set_overlay(QImage overlay);
    const QImage& overlay() const noexcept { return overlay_; }
    // A line over the image (a load error, "no beauty"); empty hides it.
    void set_message(const QString& text);
    const QString& message() const noexcept { return message_; }
    // A line along the bottom, over the image (which stays visible): why a file shows less
    // than it holds.
    void set_notice(const QString& text);
    const QString& notice() const noexcept { return notice_; }

    // Display-window coordinates of a widget position (pixel (x, y) spans [x, x + 1)), and
    // back. widget_coords({x + 0.5, y + 0.5}) is the centre of pixel (x, y) on screen.
    QPointF image_coords(QPointF widget_pos) const;
    QPointF widget_coords(QPointF image_pos) const;
    // The pixel under a widget position, when it is inside the display window.
    std::optional<QPoint> pixel_at(QPointF widget_pos) const;

    double zoom() const noexcept { return zoom_; }  // screen pixels per image pixel
    // Keeps the image point under `anchor` (a widget position) where it is.
    void set_zoom(double zoom, QPointF anchor);
    void zoom_in();
    void zoom_out();
    void fit();
    void actual_size();  // 1:1, centred on what is in the middle now
    // Pans so the image point `image_pos` sits in the middle of the widget.
    void center_on(QPointF image_pos);
    bool fitting() const noexcept { return fitting_; }

    // Text for the pixel under the cursor; the canvas calls it on hover.
    using Readout = std::function<QString(int x, int y)>;
    void set_readout(Readout readout) { readout_ = std::move(readout); }
    const QString& readout_text() const noexcept { return readout_text_; }
    // Re-reads the readout at the last hovered pixel (after the model changed).
    void refresh_readout();
    std::optional<QPoint> hovered_pixel() const noexcept { return hovered_; }
    // Reads out a pixel as if the cursor were over it (for scripted screenshots).
    void set_hovered_pixel(std::optional<QPoint> pixel);

    static constexpr double kMinZoom = 1.0 / 64.0;
    static constexpr double kMaxZoom = 64.0;

signals:
    void hovered(int x, int y);
    void picked(int x, int y, Qt::KeyboardModifiers modifiers);
    void readout_changed(const QString& text);
    void view_changed();
    // After a paint that drew an image: what the user sees (the benchmark waits for it).
    void image_shown();

protected:
    void paintEvent(QPaintEvent* event) override;
    void resizeEvent(QResizeEvent* event) override;
    void wheelEvent(QWheelEvent* event) override;
    void mousePressEvent(QMouseEvent* event) override;
    void mouseMoveEvent(QMouseEvent* event) override;
    void mouseReleaseEvent(QMouseEvent* event) override;
    void leaveEvent(QEvent* event) override;

private:
    void update_hover(QPointF widget_pos);
    QRectF image_rect() const;  // the display window on screen

    std::shared_ptr<const DisplayImage> image_;
    QImage qimage_;  // a view of image_'s pixels, no copy
    QImage overlay_;
    QString message_;
    QString notice_;
    double zoom_ = 1.0;
    QPointF offset_;  // widget position of the display window's top-left corner
    bool fitting_ = true;

    // A press turns into a pan once it moves further than this; otherwise it is a pick.
    static constexpr double kDragThreshold = 4.0;
    std::optional<QPointF> press_;
    Qt::MouseButton press_button_ = Qt::NoButton;
    QPointF last_drag_;
    bool dragging_ = false;

    Readout readout_;
    QString readout_text_;
    std::optional<QPoint> hovered_;
};

}  // namespace cryptomatte::viewer
