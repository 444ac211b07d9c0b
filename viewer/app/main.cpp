// cryptomatte-viewer: open Cryptomatte EXRs, click pixels to pick names, see the matte live.
#include "app/image_canvas.h"
#include "app/main_window.h"
#include "model/allocator.h"

#include <cryptomatte/parallel.h>

#include <QApplication>
#include <QCommandLineParser>
#include <QDir>
#include <QLineEdit>
#include <QTimer>

#include <cstdio>

using namespace cryptomatte::viewer;

namespace {

// The installed config first, then the one in the source tree (running from a build).
std::vector<std::filesystem::path> shipped_configs() {
    const std::filesystem::path bin = QCoreApplication::applicationDirPath().toStdString();
    return {bin / ".." / "share" / "cryptomatte" / "ocio" / "config.ocio",
            std::filesystem::path(CRYPTOMATTE_VIEWER_SOURCE_OCIO)};
}

}  // namespace

int main(int argc, char** argv) {
    keep_freed_memory();
    QApplication app(argc, argv);
    cryptomatte::init_openexr_threads();  // OpenEXR's own pool, once, for every core
    QApplication::setOrganizationName(QStringLiteral("cryptomatte"));
    QApplication::setApplicationName(QStringLiteral("cryptomatte-viewer"));
    QApplication::setApplicationVersion(QStringLiteral(CRYPTOMATTE_VIEWER_VERSION));

    QCommandLineParser parser;
    parser.setApplicationDescription(
        QStringLiteral("Open Cryptomatte EXRs, click pixels to pick names, see the matte live."));
    parser.addHelpOption();
    parser.addVersionOption();
    parser.addPositionalArgument(
        QStringLiteral("file"),
        QStringLiteral("An EXR, or a sequence: shot.####.exr, shot.%04d.exr"));
    const QCommandLineOption mode({"m", "mode"}, "beauty, colors, edges, matte or highlight.",
                                  "mode");
    const QCommandLineOption select({"s", "select"}, "The matte list to start with.", "list");
    const QCommandLineOption type({"l", "layer", "type"}, "The Cryptomatte type to show.", "type");
    const QCommandLineOption exposure("exposure", "Exposure in stops.", "stops");
    const QCommandLineOption screenshot(
        "screenshot", "Save the window to this PNG once the file is loaded, then quit.", "png");
    const QCommandLineOption size("size", "Window size, e.g. 1280x720.", "WxH");
    const QCommandLineOption hover("hover", "Read out this pixel as if hovered, e.g. 600,389.",
                                   "x,y");
    const QCommandLineOption no_settings("no-settings", "Neither read nor write saved settings.");
    parser.addOptions({mode, select, type, exposure, screenshot, size, hover, no_settings});
    parser.process(app);

    std::optional<ViewMode> start_mode;
    if (parser.isSet(mode)) {
        start_mode = parse_view_mode(parser.value(mode).toStdString());
        if (!start_mode) {
            std::fprintf(stderr, "cryptomatte-viewer: error: unknown mode '%s'\n",
                         qPrintable(parser.value(mode)));
            return 2;
        }
    }

    MainWindow::Options options;
    options.ocio_configs = shipped_configs();
    options.use_settings = !parser.isSet(no_settings) && !parser.isSet(screenshot);
    MainWindow window(options);
    if (parser.isSet(size)) {
        const QStringList wh = parser.value(size).split('x');
        if (wh.size() == 2) window.resize(wh[0].toInt(), wh[1].toInt());
    }
    if (start_mode) window.set_mode(*start_mode);
    if (parser.isSet(exposure)) window.set_exposure(parser.value(exposure).toDouble());
    window.show();

    // The first load finishing applies --layer and --select (a type needs the frame).
    bool applied = false;
    QObject::connect(&window, &MainWindow::load_finished, &window, [&] {
        if (!applied) {
            applied = true;
            if (parser.isSet(type)) window.set_type(parser.value(type));
            if (parser.isSet(select)) {
                window.matte_list_field()->setText(parser.value(select));
                window.apply_matte_list();
            }
            if (parser.isSet(hover)) {
                const QStringList xy = parser.value(hover).split(',');
                if (xy.size() == 2)
                    window.canvas()->set_hovered_pixel(QPoint(xy[0].toInt(), xy[1].toInt()));
            }
        }
        if (!parser.isSet(screenshot) || window.loading()) return;
        QTimer::singleShot(200, &window, [&] {
            const QString out = parser.value(screenshot);
            if (!window.grab().save(out)) {
                std::fprintf(stderr, "cryptomatte-viewer: error: cannot write %s\n",
                             qPrintable(out));
                QApplication::exit(1);
                return;
            }
            QApplication::exit(0);
        });
    });

    if (!parser.positionalArguments().isEmpty()) {
        window.open(parser.positionalArguments().front());
    } else if (parser.isSet(screenshot)) {
        QTimer::singleShot(200, &window, [&] {
            QApplication::exit(window.grab().save(parser.value(screenshot)) ? 0 : 1);
        });
    }
    return QApplication::exec();
}
