#include "app/frame_slider.h"

#include <QPainter>
#include <QStyleOptionSlider>

namespace cryptomatte::viewer {

FrameSlider::FrameSlider(QWidget* parent) : QSlider(Qt::Horizontal, parent) {
    setMinimumHeight(sizeHint().height() + 6);  // room for the marks under the groove
}

void FrameSlider::set_missing(std::vector<bool> missing) {
    missing_ = std::move(missing);
    update();
}

void FrameSlider::set_cached(std::vector<bool> cached) {
    if (cached == cached_) return;
    cached_ = std::move(cached);
    update();
}

void FrameSlider::paintEvent(QPaintEvent* event) {
    QSlider::paintEvent(event);
    QStyleOptionSlider option;
    initStyleOption(&option);
    const QRect groove = style()->subControlRect(QStyle::CC_Slider, &option, QStyle::SC_SliderGroove, this);
    const QRect handle = style()->subControlRect(QStyle::CC_Slider, &option, QStyle::SC_SliderHandle, this);
    const int span = groove.width() - handle.width();
    const int frames = maximum() - minimum() + 1;
    if (frames <= 0 || span <= 0) return;
    QPainter painter(this);
    const int y = height() - 4;
    const auto mark = [&](const std::vector<bool>& which, const QColor& colour, int row) {
        for (std::size_t i = 0; i < which.size(); ++i) {
            if (!which[i]) continue;
            const int v = minimum() + static_cast<int>(i);
            const int x = groove.left() + handle.width() / 2 +
                          QStyle::sliderPositionFromValue(minimum(), maximum(), v, span);
            const int w = std::max(2, span / frames);
            painter.fillRect(QRect(x - w / 2, y + row, w, 2), colour);
        }
    };
    mark(cached_, QColor(80, 170, 90), 0);
    mark(missing_, QColor(220, 60, 60), 2);
}

}  // namespace cryptomatte::viewer
