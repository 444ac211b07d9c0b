// cryptomatte-viewer: open Cryptomatte EXRs, click pixels to pick names, see the matte live.
#include "app/image_canvas.h"
#include "app/main_window.h"
#include "model/allocator.h"

#include <cryptomatte/parallel.h>

#include <QApplication>
#include <QCommandLineParser>
#include <QCoreApplication>
#include <QPoint>
#include <QSize>
#include <QDir>
#include <QLineEdit>
#include <QTimer>

#include <cstdio>
#include <optional>
#include <variant>

using namespace cryptomatte::viewer;

namespace {

// The command line, checked before any window exists: --help, --version and every bad
// argument work without a display (a QCoreApplication parses; the QApplication comes after).
struct Arguments {
    std::optional<QString> file;
    std::optional<ViewMode> mode;
    std::optional<QString> select;
    std::optional<QString> type;
    std::optional<double> exposure;
    std::optional<QString> screenshot;
    std::optional<QSize> size;
    std::optional<QPoint> hover;
    bool no_settings = false;
};

int usage_error(const QString& message) {
    std::fprintf(stderr, "cryptomatte-viewer: error: %s; see 'cryptomatte-viewer --help'\n", qPrintable(message));
    return 2;
}

// The arguments, or the exit code: 0 after --help or --version, 2 for a bad argument.
std::variant<Arguments, int> parse_arguments(int argc, char** argv) {
    QCoreApplication app(argc, argv);
    QCoreApplication::setApplicationName(QStringLiteral("cryptomatte-viewer"));
    QCoreApplication::setApplicationVersion(QStringLiteral(CRYPTOMATTE_VIEWER_VERSION));
    QCommandLineParser parser;
    parser.setApplicationDescription(
        QStringLiteral("Open Cryptomatte EXRs, click pixels to pick names, see the matte live.\n"
                       "Exit codes: 0 success, 1 the file could not be loaded or the screenshot "
                       "written (--screenshot), 2 usage error."));
    const QCommandLineOption help = parser.addHelpOption();
    const QCommandLineOption version = parser.addVersionOption();
    parser.addPositionalArgument(QStringLiteral("file"),
                                 QStringLiteral("An EXR, or a sequence: shot.####.exr, shot.%04d.exr"));
    const QCommandLineOption mode({"m", "mode"}, "beauty, colors, edges, matte, highlight or outline.", "mode");
    const QCommandLineOption select({"s", "select"}, "The matte list to start with.", "list");
    const QCommandLineOption type({"l", "layer", "type"}, "The Cryptomatte type to show.", "type");
    const QCommandLineOption exposure("exposure", "Exposure in stops.", "stops");
    const QCommandLineOption screenshot(
        "screenshot", "Save the window to this PNG once the file is loaded, then quit.", "png");
    const QCommandLineOption size("size", "Window size, e.g. 1280x720.", "WxH");
    const QCommandLineOption hover("hover", "Read out this pixel as if hovered, e.g. 600,389.", "x,y");
    const QCommandLineOption no_settings("no-settings", "Neither read nor write saved settings.");
    parser.addOptions({mode, select, type, exposure, screenshot, size, hover, no_settings});
    if (!parser.parse(QCoreApplication::arguments())) return usage_error(parser.errorText());
    if (parser.isSet(help)) {
        std::fputs(qPrintable(parser.helpText()), stdout);
        return 0;
    }
    if (parser.isSet(version)) {
        std::printf("cryptomatte-viewer %s\n", CRYPTOMATTE_VIEWER_VERSION);
        return 0;
    }

    Arguments a;
    const QStringList files = parser.positionalArguments();
    if (files.size() > 1) return usage_error(QStringLiteral("one file or sequence at a time, not %1").arg(files.size()));
    if (!files.isEmpty()) a.file = files.front();
    if (parser.isSet(mode)) {
        a.mode = parse_view_mode(parser.value(mode).toStdString());
        if (!a.mode)
            return usage_error(QStringLiteral("--mode: unknown mode '%1' (beauty, colors, edges, matte, highlight, outline)")
                                   .arg(parser.value(mode)));
    }
    if (parser.isSet(select)) a.select = parser.value(select);
    if (parser.isSet(type)) a.type = parser.value(type);
    if (parser.isSet(exposure)) {
        bool ok = false;
        a.exposure = parser.value(exposure).toDouble(&ok);
        if (!ok) return usage_error(QStringLiteral("--exposure: '%1' is not a number").arg(parser.value(exposure)));
    }
    if (parser.isSet(screenshot)) {
        a.screenshot = parser.value(screenshot);
        if (!a.screenshot->endsWith(QStringLiteral(".png"), Qt::CaseInsensitive))
            return usage_error(QStringLiteral("--screenshot: %1: the screenshot is a PNG; end the name in .png").arg(*a.screenshot));
    }
    if (parser.isSet(size)) {
        const QStringList wh = parser.value(size).split('x');
        bool w_ok = false, h_ok = false;
        const int w = wh.size() == 2 ? wh[0].toInt(&w_ok) : 0, h = wh.size() == 2 ? wh[1].toInt(&h_ok) : 0;
        if (!w_ok || !h_ok || w <= 0 || h <= 0)
            return usage_error(QStringLiteral("--size: '%1' is not WIDTHxHEIGHT, e.g. 1280x720").arg(parser.value(size)));
        a.size = QSize(w, h);
    }
    if (parser.isSet(hover)) {
        const QStringList xy = parser.value(hover).split(',');
        bool x_ok = false, y_ok = false;
        const int x = xy.size() == 2 ? xy[0].toInt(&x_ok) : 0, y = xy.size() == 2 ? xy[1].toInt(&y_ok) : 0;
        if (!x_ok || !y_ok) return usage_error(QStringLiteral("--hover: '%1' is not X,Y, e.g. 600,389").arg(parser.value(hover)));
        a.hover = QPoint(x, y);
    }
    a.no_settings = parser.isSet(no_settings);
    return a;
}

}  // namespace

int main(int argc, char** argv) {
    const auto parsed = parse_arguments(argc, argv);
    if (const int* code = std::get_if<int>(&parsed)) return *code;
    const Arguments& args = std::get<Arguments>(parsed);

    keep_freed_memory();
    QApplication app(argc, argv);
    cryptomatte::init_openexr_threads();  // OpenEXR's own pool, once, for every core
    QApplication::setOrganizationName(QStringLiteral("cryptomatte"));
    QApplication::setApplicationName(QStringLiteral("cryptomatte-viewer"));
    QApplication::setApplicationVersion(QStringLiteral(CRYPTOMATTE_VIEWER_VERSION));

    MainWindow::Options options;
    options.ocio_configs = cryptomatte::shipped_ocio_configs();  // installed, then the source tree's
    options.use_settings = !args.no_settings && !args.screenshot;
    if (args.type) options.type = args.type->toStdString();
    if (args.screenshot) {
        // One view, then quit: read in one go only what the picture shows (the beauty for
        // the modes that draw it, and for a readout, which lists its values).
        options.progressive = LoadRequest::Progressive::Never;
        options.scope = LoadRequest::Scope::Shown;
        options.image_channels = !args.mode || *args.mode == ViewMode::Beauty || *args.mode == ViewMode::Highlight ||
                                 args.hover.has_value();
    }
    MainWindow window(options);
    if (args.size) window.resize(*args.size);
    if (args.mode) window.set_mode(*args.mode, true);
    if (args.exposure) window.set_exposure(*args.exposure);
    window.show();

    // The screenshot, once: after the line edit's clear button has faded in (160 ms) and the
    // manifest's columns are laid out.
    bool shot = false;
    const auto shoot = [&] {
        if (shot || window.outline_pending()) return;
        shot = true;
        QTimer::singleShot(200, &window, [&] {
            const QString out = *args.screenshot;
            if (!window.grab().save(out)) {
                std::fprintf(stderr, "cryptomatte-viewer: error: %s: cannot write the screenshot\n", qPrintable(out));
                QApplication::exit(1);
                return;
            }
            QApplication::exit(0);
        });
    };

    // The first load finishing applies --layer and --select (a type needs the frame).
    bool applied = false;
    QObject::connect(&window, &MainWindow::load_finished, &window, [&] {
        if (!applied) {
            applied = true;
            if (args.type && !window.model().file()) {
                // Nothing loaded, so no type to choose: the load error says why.
            } else if (args.type) {
                if (const QString error = window.set_type(*args.type); !error.isEmpty()) {
                    std::fprintf(stderr, "cryptomatte-viewer: error: --layer: %s\n", qPrintable(error));
                    QApplication::exit(2);
                    return;
                }
            }
            if (args.select) {
                window.matte_list_field()->setText(*args.select);
                window.apply_matte_list();
            }
            if (args.hover) window.canvas()->set_hovered_pixel(*args.hover);
        }
        if (!args.screenshot || window.loading()) return;
        if (window.model().state() == ImageModel::State::Failed) {
            std::fprintf(stderr, "cryptomatte-viewer: error: %s\n", window.model().error().c_str());
            QApplication::exit(1);
            return;
        }
        shoot();
    });
    // Once the manifest's tree and the frame's figures are in too, so the picture is the window as a user
    // gets it, and the same every run.
    QObject::connect(&window, &MainWindow::outline_updated, &window, [&] {
        if (applied && args.screenshot && !window.loading() && window.model().state() != ImageModel::State::Failed)
            shoot();
    });

    if (args.file) {
        // From the event loop: a file that fails at once finishes its load there, where exiting works.
        QTimer::singleShot(0, &window, [&] { window.open(*args.file); });
    } else if (args.screenshot) {
        QTimer::singleShot(200, &window, [&] { QApplication::exit(window.grab().save(*args.screenshot) ? 0 : 1); });
    }
    return QApplication::exec();
}