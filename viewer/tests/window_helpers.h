// Driving the real window in tests: make one on the shipped OCIO config without touching the
// user's settings, open a file and wait for it, and aim the mouse at image pixels through the
// canvas's own transform.
#pragma once

#include "fixtures.h"

#include "app/image_canvas.h"
#include "app/main_window.h"

#include <QSignalSpy>
#include <QTest>

#include <cmath>
#include <memory>

namespace cryptomatte::viewer::test {

inline MainWindow::Options window_options(bool use_settings = false) {
    MainWindow::Options options;
    options.ocio_configs = {kShippedConfig};
    options.use_settings = use_settings;
    return options;
}

inline std::unique_ptr<MainWindow> make_window(bool use_settings = false) {
    return std::make_unique<MainWindow>(window_options(use_settings));
}

// Waits until the manifest's tree and the frame's figures are in the panel.
inline bool wait_for_outline(MainWindow& window, int timeout_ms = 60000) {
    return QTest::qWaitFor([&] { return !window.outline_pending(); }, timeout_ms);
}

// Opens `path` and waits for the whole frame (or the failure), and its tree.
inline bool open_and_wait(MainWindow& window, const QString& path, int timeout_ms = 60000) {
    QSignalSpy finished(&window, &MainWindow::load_finished);
    window.open(path);
    return (finished.count() > 0 || finished.wait(timeout_ms)) && wait_for_outline(window, timeout_ms);
}

// A widget position inside image pixel (x, y): the one under its centre. Mouse positions
// are whole widget pixels, each spanning [p, p + 1), hence floor rather than rounding.
inline QPoint widget_pos(const ImageCanvas& canvas, int x, int y) {
    const QPointF centre = canvas.widget_coords(QPointF(x + 0.5, y + 0.5));
    return QPoint(static_cast<int>(std::floor(centre.x())),
                  static_cast<int>(std::floor(centre.y())));
}

inline void hover(ImageCanvas& canvas, int x, int y) {
    QTest::mouseMove(&canvas, widget_pos(canvas, x, y));
}

inline void click(ImageCanvas& canvas, int x, int y, Qt::KeyboardModifiers modifiers = {}) {
    QTest::mouseClick(&canvas, Qt::LeftButton, modifiers, widget_pos(canvas, x, y));
}

}  // namespace cryptomatte::viewer::test
