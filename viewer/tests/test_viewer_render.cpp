// Image-diff tests of what the window draws: the main canvas grabbed at a fixed size and
// compared with a reference PNG in viewer/tests/ref/, as tests/test_image_diff.cpp does for
// the CLI. A case fails when more than `fail_percent` of the pixels differ by more than
// `fail_threshold` code values in some channel, or when any channel of any pixel differs by
// more than `hard_fail`. Smooth down-scaling may move a code value or two between Qt builds;
// a changed palette, matte or transform moves far more. References are rewritten only on
// purpose, by `test_viewer_render --regenerate-references`, which ctest never passes.
// moc reads this file: no raw string literals here (Qt 6.4 moc misparses them).
#include "window_helpers.h"

#include <QApplication>
#include <QImage>
#include <QLineEdit>

#include <algorithm>
#include <string>
#include <vector>

using namespace cryptomatte;
using namespace cryptomatte::viewer;
using namespace cryptomatte::viewer::test;

namespace {

const QString kReferences = QStringLiteral(CRYPTOMATTE_VIEWER_REFERENCES);
bool g_regenerate = false;  // --regenerate-references

struct Diff {
    int max_difference = 0;
    double percent_over_threshold = 0.0;
    QPoint worst;
};

Diff compare(const QImage& actual, const QImage& expected, int threshold) {
    Diff d;
    const QImage a = actual.convertToFormat(QImage::Format_RGB32);
    const QImage e = expected.convertToFormat(QImage::Format_RGB32);
    long long over = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            const QRgb pa = a.pixel(x, y), pe = e.pixel(x, y);
            const int diff =
                std::max({std::abs(qRed(pa) - qRed(pe)), std::abs(qGreen(pa) - qGreen(pe)),
                          std::abs(qBlue(pa) - qBlue(pe))});
            if (diff > threshold) ++over;
            if (diff > d.max_difference) {
                d.max_difference = diff;
                d.worst = QPoint(x, y);
            }
        }
    d.percent_over_threshold =
        100.0 * static_cast<double>(over) / (static_cast<double>(a.width()) * a.height());
    return d;
}

}  // namespace

class TestViewerRender : public QObject {
    Q_OBJECT

private:
    std::unique_ptr<MainWindow> window_;

    // The canvas as the user sees it for one mode, selection and view.
    QImage draw(const QString& mode, const QString& matte_list, QSize size, double zoom) {
        window_->canvas()->setFixedSize(size);
        window_->set_mode(*parse_view_mode(mode.toStdString()));
        window_->matte_list_field()->setText(matte_list);
        window_->apply_matte_list();
        window_->canvas()->fit();
        if (zoom > 0) {
            window_->canvas()->set_zoom(zoom, QPointF(size.width() / 2.0, size.height() / 2.0));
            window_->canvas()->center_on(QPointF(kSphereX + 0.5, kPickY + 0.5));
        }
        return window_->canvas()->grab().toImage();
    }

private slots:
    void initTestCase() {
        window_ = make_window();
        window_->show();
        QVERIFY(QTest::qWaitForWindowExposed(window_.get()));
        QVERIFY(open_and_wait(*window_, QString::fromStdString(kCornell.string())));
        QCOMPARE(window_->model().state(), ImageModel::State::Ready);
        QVERIFY(window_->display_transform().uses_ocio());
    }

    void matches_reference_data() {
        QTest::addColumn<QString>("mode");
        QTest::addColumn<QString>("matte_list");
        QTest::addColumn<QSize>("size");
        QTest::addColumn<double>("zoom");  // 0: fit
        QTest::addColumn<int>("fail_threshold");
        QTest::addColumn<double>("fail_percent");
        QTest::addColumn<int>("hard_fail");
        // Fitted at half size (smooth scaling); zoomed 4x (exact pixels).
        QTest::newRow("cornell_colors_selection")
            << "colors"
            << "\"has_\\*_asterisk\", sphere_*" << QSize(480, 270) << 0.0 << 2 << 0.5 << 48;
        QTest::newRow("cornell_matte_rect") << "matte"
                                            << "*Rect*" << QSize(480, 270) << 0.0 << 2 << 0.5 << 48;
        QTest::newRow("cornell_edges_zoom") << "edges"
                                            << "" << QSize(320, 180) << 4.0 << 0 << 0.0 << 1;
    }

    void matches_reference() {
        QFETCH(QString, mode);
        QFETCH(QString, matte_list);
        QFETCH(QSize, size);
        QFETCH(double, zoom);
        QFETCH(int, fail_threshold);
        QFETCH(double, fail_percent);
        QFETCH(int, hard_fail);

        const QImage actual = draw(mode, matte_list, size, zoom);
        QCOMPARE(actual.size(), size);
        const QString reference = kReferences + "/" + QTest::currentDataTag() + ".png";
        if (g_regenerate) {
            QVERIFY(actual.save(reference));
            QSKIP(qPrintable("regenerated " + reference));
        }
        QImage expected(reference);
        QVERIFY2(!expected.isNull(),
                 qPrintable("missing reference " + reference +
                            "; write it on purpose with test_viewer_render --regenerate-references"));
        QCOMPARE(expected.size(), actual.size());
        const Diff d = compare(actual, expected, fail_threshold);
        QVERIFY2(d.percent_over_threshold <= fail_percent,
                 qPrintable(QStringLiteral("%1% of pixels differ by more than %2")
                                .arg(d.percent_over_threshold)
                                .arg(fail_threshold)));
        QVERIFY2(d.max_difference <= hard_fail,
                 qPrintable(QStringLiteral("worst pixel (%1, %2) differs by %3")
                                .arg(d.worst.x())
                                .arg(d.worst.y())
                                .arg(d.max_difference)));
    }

    // The comparison itself must be able to fail.
    void different_views_differ() {
        const QImage colours = draw("colors", "", QSize(480, 270), 0.0);
        const QImage selected = draw("colors", "sphere_*", QSize(480, 270), 0.0);
        const Diff d = compare(colours, selected, 2);
        QVERIFY(d.percent_over_threshold > 1.0);
        QVERIFY(d.max_difference > 48);
        const QImage exposed = [&] {
            window_->set_exposure(2.0);
            const QImage image = draw("colors", "", QSize(480, 270), 0.0);
            window_->set_exposure(0.0);
            return image;
        }();
        QVERIFY(compare(colours, exposed, 2).percent_over_threshold > 10.0);
    }
};

// --regenerate-references rewrites viewer/tests/ref/ instead of comparing: by hand only.
int main(int argc, char** argv) {
    std::vector<char*> args(argv, argv + argc);
    const auto flag = std::find_if(args.begin(), args.end(),
                                   [](const char* a) { return std::string(a) == "--regenerate-references"; });
    if (flag != args.end()) {
        g_regenerate = true;
        args.erase(flag);
    }
    int count = static_cast<int>(args.size());
    QApplication app(count, args.data());
    TestViewerRender test;
    return QTest::qExec(&test, count, args.data());
}
#include "test_viewer_render.moc"
