#include "app/image_canvas.h"

#include <QMouseEvent>
#include <QPainter>
#include <QWheelEvent>

#include <algorithm>
#include <cmath>

namespace cryptomatte::viewer {

ImageCanvas::ImageCanvas(QWidget* parent) : QWidget(parent) {
    setMouseTracking(true);
    setFocusPolicy(Qt::StrongFocus);
    setMinimumSize(160, 120);
    setAttribute(Qt::WA_OpaquePaintEvent);
}

void ImageCanvas::set_image(std::shared_ptr<const DisplayImage> image) {
    const QSize old_size = qimage_.size();
    image_ = std::move(image);
    if (!image_ || image_->empty()) {
        image_.reset();
        qimage_ = QImage();
    } else {
        // 0xAARRGGBB words are exactly Format_RGB32; the QImage only borrows them.
        qimage_ = QImage(reinterpret_cast<const uchar*>(image_->pixels.data()), image_->width(),
                         image_->height(), image_->width() * 4, QImage::Format_RGB32);
    }
    if (!qimage_.isNull() && (fitting_ || qimage_.size() != old_size)) fit();
    refresh_readout();
    update();
}

void ImageCanvas::image_updated() { update(); }

void ImageCanvas::set_message(const QString& text) {
    if (text == message_) return;
    message_ = text;
    update();
}

void ImageCanvas::set_notice(const QString& text) {
    if (text == notice_) return;
    notice_ = text;
    update();
}

QRectF ImageCanvas::image_rect() const {
    return QRectF(offset_, QSizeF(qimage_.width() * zoom_, qimage_.height() * zoom_));
}

QPointF ImageCanvas::image_coords(QPointF widget_pos) const {
    const QPointF origin =
        image_ ? QPointF(image_->display_window.xmin, image_->display_window.ymin) : QPointF();
    return (widget_pos - offset_) / zoom_ + origin;
}

QPointF ImageCanvas::widget_coords(QPointF image_pos) const {
    const QPointF origin =
        image_ ? QPointF(image_->display_window.xmin, image_->display_window.ymin) : QPointF();
    return (image_pos - origin) * zoom_ + offset_;
}

std::optional<QPoint> ImageCanvas::pixel_at(QPointF widget_pos) const {
    if (!image_) return std::nullopt;
    const QPointF p = image_coords(widget_pos);
    const int x = static_cast<int>(std::floor(p.x())), y = static_cast<int>(std::floor(p.y()));
    if (!image_->display_window.contains(x, y)) return std::nullopt;
    return QPoint(x, y);
}

void ImageCanvas::set_zoom(double zoom, QPointF anchor) {
    zoom = std::clamp(zoom, kMinZoom, kMaxZoom);
    const QPointF under = (anchor - offset_) / zoom_;
    zoom_ = zoom;
    offset_ = anchor - under * zoom_;
    fitting_ = false;
    update();
    emit view_changed();
}

void ImageCanvas::zoom_in() { set_zoom(zoom_ * 2.0, QRectF(rect()).center()); }
void ImageCanvas::zoom_out() { set_zoom(zoom_ / 2.0, QRectF(rect()).center()); }
void ImageCanvas::actual_size() { set_zoom(1.0, QRectF(rect()).center()); }

void ImageCanvas::center_on(QPointF image_pos) {
    offset_ += QRectF(rect()).center() - widget_coords(image_pos);
    fitting_ = false;
    update();
    emit view_changed();
}

void ImageCanvas::fit() {
    fitting_ = true;
    if (qimage_.isNull() || width() <= 0 || height() <= 0) return;
    zoom_ = std::clamp(std::min(static_cast<double>(width()) / qimage_.width(),
                                static_cast<double>(height()) / qimage_.height()),
                       kMinZoom, kMaxZoom);
    offset_ = QPointF((width() - qimage_.width() * zoom_) / 2.0,
                      (height() - qimage_.height() * zoom_) / 2.0);
    update();
    emit view_changed();
}

void ImageCanvas::refresh_readout() {
    const QString text = hovered_ && readout_ ? readout_(hovered_->x(), hovered_->y()) : QString();
    if (text == readout_text_) return;
    readout_text_ = text;
    emit readout_changed(readout_text_);
}

void ImageCanvas::set_hovered_pixel(std::optional<QPoint> pixel) {
    hovered_ = pixel;
    refresh_readout();
}

void ImageCanvas::update_hover(QPointF widget_pos) {
    const auto pixel = pixel_at(widget_pos);
    if (pixel == hovered_) return;
    hovered_ = pixel;
    if (pixel) emit hovered(pixel->x(), pixel->y());
    refresh_readout();
}

void ImageCanvas::set_overlay(QImage overlay) {
    if (overlay.isNull() && overlay_.isNull()) return;
    overlay_ = std::move(overlay);
    update();
}

void ImageCanvas::paintEvent(QPaintEvent*) {
    QPainter painter(this);
    painter.fillRect(rect(), QColor(48, 48, 48));
    if (!qimage_.isNull()) {
        // Smooth when shrinking; exact pixels when magnifying, so picks can be aimed.
        painter.setRenderHint(QPainter::SmoothPixmapTransform, zoom_ < 1.0);
        const QRectF target = image_rect();
        if (image_->complete()) {
            painter.drawImage(target, qimage_);
        } else {
            const auto ranges = image_->valid_ranges();
            const int top = image_->display_window.ymin;
            for (std::size_t i = 0; i < ranges.size(); ++i) {
                const int first = ranges[i].first - top, last = ranges[i].second - top;
                // Down to the next valid run; the first also covers anything above it.
                const int from = i == 0 ? 0 : first;
                const int to = i + 1 < ranges.size() ? ranges[i + 1].first - top : qimage_.height();
                const QRectF source(0, first, qimage_.width(), last - first + 1);
                const QRectF dest(target.x(), target.y() + from * zoom_, target.width(),
                                  (to - from) * zoom_);
                painter.drawImage(dest, qimage_, source);
            }
        }
        if (!overlay_.isNull()) painter.drawImage(target, overlay_);
        painter.setPen(QColor(96, 96, 96));
        painter.setBrush(Qt::NoBrush);
        painter.drawRect(target.adjusted(-0.5, -0.5, 0.5, 0.5));
    }
    if (!message_.isEmpty()) {
        const QRect box = rect().adjusted(12, 12, -12, -12);
        painter.setPen(QColor(235, 235, 235));
        const QRect text = painter.boundingRect(box, Qt::AlignCenter | Qt::TextWordWrap, message_);
        painter.fillRect(text.adjusted(-10, -6, 10, 6), QColor(0, 0, 0, 170));
        painter.drawText(box, Qt::AlignCenter | Qt::TextWordWrap, message_);
    }
    if (!notice_.isEmpty()) {
        const QRect box = rect().adjusted(12, 12, -12, -12);
        const QRect text = painter.boundingRect(box, Qt::AlignBottom | Qt::AlignHCenter | Qt::TextWordWrap, notice_);
        painter.fillRect(text.adjusted(-10, -6, 10, 6), QColor(90, 20, 20, 200));
        painter.setPen(QColor(245, 235, 235));
        painter.drawText(box, Qt::AlignBottom | Qt::AlignHCenter | Qt::TextWordWrap, notice_);
    }
    if (!qimage_.isNull()) emit image_shown();
}

void ImageCanvas::resizeEvent(QResizeEvent*) {
    if (fitting_) fit();
}

void ImageCanvas::wheelEvent(QWheelEvent* event) {
    // One notch (120) zooms by a factor of sqrt(2).
    const double notches = event->angleDelta().y() / 120.0;
    if (notches != 0.0) set_zoom(zoom_ * std::pow(2.0, notches / 2.0), event->position());
    event->accept();
}

void ImageCanvas::mousePressEvent(QMouseEvent* event) {
    update_hover(event->position());
    if (event->button() != Qt::LeftButton && event->button() != Qt::MiddleButton) return;
    press_ = event->position();
    press_button_ = event->button();
    last_drag_ = event->position();
    // The middle button always pans.
    dragging_ = event->button() == Qt::MiddleButton;
    event->accept();
}

void ImageCanvas::mouseMoveEvent(QMouseEvent* event) {
    if (press_) {
        if (!dragging_ && QLineF(*press_, event->position()).length() > kDragThreshold)
            dragging_ = true;
        if (dragging_) {
            offset_ += event->position() - last_drag_;
            last_drag_ = event->position();
            fitting_ = false;
            update();
            emit view_changed();
        }
    }
    update_hover(event->position());
}

void ImageCanvas::mouseReleaseEvent(QMouseEvent* event) {
    if (!press_ || event->button() != press_button_) return;
    const bool was_drag = dragging_;
    press_.reset();
    dragging_ = false;
    if (was_drag || event->button() != Qt::LeftButton) return;
    if (const auto pixel = pixel_at(event->position()))
        emit picked(pixel->x(), pixel->y(), event->modifiers());
}

void ImageCanvas::leaveEvent(QEvent*) {
    hovered_.reset();
    refresh_readout();
}

}  // namespace cryptomatte::viewer
