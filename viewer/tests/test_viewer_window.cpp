// The window on the bundled cornellBox sample, driven like a user: hovering and clicking
// known pixels through the canvas transform, Ctrl+click and the Remove toggle, the matte-list
// field, the manifest tree, types, sequences, broken files, drag and drop, export, the
// clipboard, shortcuts and remembered settings.
// moc reads this file: no raw string literals here (Qt 6.4 moc misparses them).
#include "window_helpers.h"

#include "app/frame_slider.h"
#include "app/manifest_panel.h"
#include "app/wrapped_text.h"

#include "support/synthetic_exr.h"

#include "app/text_fit.h"

#include <cryptomatte/matte_list.h>

#include <cryptomatte/image_io.h>

#include <QAction>
#include <QApplication>
#include <QClipboard>
#include <QComboBox>
#include <QLabel>
#include <QLineEdit>
#include <QMimeData>
#include <QProgressBar>
#include <QSettings>
#include <QSlider>
#include <QCheckBox>
#include <QStatusBar>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QTextDocument>
#include <QToolBar>
#include <QTreeView>
#include <QUrl>

using namespace cryptomatte;
using namespace cryptomatte::viewer;
using namespace cryptomatte::viewer::test;

namespace {

const QString kCornellPath = QString::fromStdString(kCornell.string());

double matte_sum(const MainWindow& w) { return w.model().matte().sum(); }

// One ID shared by two names, so the manifest has a collision.
void write_collision(const std::filesystem::path& path) {
    const Box box{0, 0, 7, 7};
    RankImage ranks(box, box, 2);
    Manifest manifest;
    const Id shared = id_from_name("flowerA.flowerA_stem.:2841");
    manifest.add("flowerA.flowerA_stem.:2841", shared);
    manifest.add("plant.smallLeaf2.:133", shared);
    manifest.add("ground", id_from_name("ground"));
    for (std::size_t i = 0; i < ranks.plane_size(); ++i) {
        ranks.ids(0)[i] = id_to_float(i % 2 ? shared : id_from_name("ground"));
        ranks.coverages(0)[i] = 1.0f;
    }
    write_cryptomatte_exr(path, {make_loaded_type("CryptoObject", std::move(ranks), std::move(manifest))});
}

}  // namespace

class TestViewerWindow : public QObject {
    Q_OBJECT

private:
    std::unique_ptr<MainWindow> window_;

    ImageCanvas& canvas() { return *window_->canvas(); }

private slots:
    void initTestCase() {
        QStandardPaths::setTestModeEnabled(true);
        QCoreApplication::setOrganizationName(QStringLiteral("cryptomatte-tests"));
        QCoreApplication::setApplicationName(QStringLiteral("test_viewer_window"));
        QSettings().clear();

        window_ = make_window();
        // The canvas exactly the display window: fitting gives zoom 1.
        window_->canvas()->setFixedSize(960, 540);
        window_->show();
        QVERIFY(QTest::qWaitForWindowExposed(window_.get()));
        QVERIFY(open_and_wait(*window_, kCornellPath));
        QCOMPARE(window_->model().state(), ImageModel::State::Ready);
        QVERIFY(canvas().has_image());
        QCOMPARE(canvas().zoom(), 1.0);
        QVERIFY(canvas().message().isEmpty());
        QVERIFY(!window_->progress_bar()->isVisible());
        QVERIFY(window_->windowTitle().startsWith("cornellBox_CryptoWildcard.0001.exr"));
    }

    void canvas_maps_coordinates() {
        const QPointF p = canvas().widget_coords(QPointF(600.5, 389.5));
        QCOMPARE(canvas().image_coords(p), QPointF(600.5, 389.5));
        QCOMPARE(*canvas().pixel_at(p), QPoint(600, 389));
        QVERIFY(!canvas().pixel_at(canvas().widget_coords(QPointF(-1, 5))));
    }

    void hover_shows_every_rank() {
        hover(canvas(), kAsteriskX, kPickY);
        QCOMPARE(*canvas().hovered_pixel(), QPoint(kAsteriskX, kPickY));
        const QString text = window_->readout_label()->text();
        QCOMPARE(text, QString::fromStdString(window_->model().readout(kAsteriskX, kPickY).text()));
        QVERIFY2(text.startsWith("pixel (600, 389)"), qPrintable(text));
        const QString hex = QString::fromStdString(id_to_hex(id_from_name("has_*_asterisk")));
        QVERIFY2(text.contains(hex + "  1.0000  has_*_asterisk"), qPrintable(text));
        QCOMPARE(text.count("\nrank "), 6);

        hover(canvas(), kSphereX, kPickY);
        QVERIFY(window_->readout_label()->text().contains("sphere_?_2"));
        hover(canvas(), 50, kPickY);
        QVERIFY(window_->readout_label()->text().contains("outside the data window"));
    }

    void clicks_pick_and_ctrl_click_removes() {
        window_->matte_list_field()->clear();
        window_->apply_matte_list();
        click(canvas(), kAsteriskX, kPickY);
        QCOMPARE(window_->matte_list_field()->text(), QString(kAsteriskList));
        QCOMPARE(window_->model().matte_list(), std::string(kAsteriskList));
        QVERIFY(std::abs(matte_sum(*window_) - kAsteriskSum) < kSumTolerance);
        // The readout under the still cursor follows the selection.
        QVERIFY(window_->readout_label()->text().contains("matte 1.0000"));

        click(canvas(), kSphereX, kPickY);
        QCOMPARE(window_->matte_list_field()->text(), QString(kBothList));
        QVERIFY(std::abs(matte_sum(*window_) - (kAsteriskSum + kSphereSum)) < kSumTolerance);

        click(canvas(), kAsteriskX, kPickY, Qt::ControlModifier);
        QCOMPARE(window_->matte_list_field()->text(), QString(kSphereList));
        QVERIFY(std::abs(matte_sum(*window_) - kSphereSum) < kSumTolerance);

        // What is drawn follows: the matte view is white on the sphere only.
        window_->set_mode(ViewMode::Matte);
        QCOMPARE(canvas().image().pixel(kSphereX, kPickY), 0xffffffffu);
        QCOMPARE(canvas().image().pixel(kAsteriskX, kPickY), 0xff000000u);
        window_->set_mode(ViewMode::Highlight);
    }

    void remove_toggle_removes_without_modifiers() {
        window_->matte_list_field()->setText(kBothList);
        window_->apply_matte_list();
        window_->remove_action()->setChecked(true);
        click(canvas(), kSphereX, kPickY);
        QCOMPARE(window_->matte_list_field()->text(), QString(kAsteriskList));
        click(canvas(), kAsteriskX, kPickY);
        QCOMPARE(window_->matte_list_field()->text(), QString());
        QCOMPARE(matte_sum(*window_), 0.0);
        window_->remove_action()->setChecked(false);
    }

    void drag_pans_and_wheel_zooms() {
        window_->matte_list_field()->clear();
        window_->apply_matte_list();
        const QPoint from = widget_pos(canvas(), kAsteriskX, kPickY);
        const QPointF before = canvas().widget_coords(QPointF(0, 0));
        QTest::mousePress(&canvas(), Qt::LeftButton, {}, from);
        QTest::mouseMove(&canvas(), from + QPoint(20, 10));
        QTest::mouseMove(&canvas(), from + QPoint(40, 20));
        QTest::mouseRelease(&canvas(), Qt::LeftButton, {}, from + QPoint(40, 20));
        QCOMPARE(canvas().widget_coords(QPointF(0, 0)), before + QPointF(40, 20));
        QCOMPARE(window_->model().matte_list(), std::string());  // a drag is not a pick
        QVERIFY(!canvas().fitting());

        // The wheel zooms about the cursor: the pixel under it stays under it.
        const QPoint at = widget_pos(canvas(), kSphereX, kPickY);
        QWheelEvent wheel(at, canvas().mapToGlobal(at), QPoint(), QPoint(0, 240), Qt::NoButton,
                          Qt::NoModifier, Qt::NoScrollPhase, false);
        QApplication::sendEvent(&canvas(), &wheel);
        QCOMPARE(canvas().zoom(), 2.0);
        QCOMPARE(*canvas().pixel_at(at), QPoint(kSphereX, kPickY));

        // Picking works the same zoomed in, aimed through the transform.
        canvas().set_zoom(3.0, QPointF(480, 270));
        canvas().center_on(QPointF(kAsteriskX + 0.5, kPickY + 0.5));
        click(canvas(), kAsteriskX, kPickY);
        QCOMPARE(window_->model().matte_list(), std::string(kAsteriskList));
        canvas().fit();
        QCOMPARE(canvas().zoom(), 1.0);
    }

    void shortcuts() {
        window_->activateWindow();
        QVERIFY(QTest::qWaitForWindowActive(window_.get()));
        canvas().setFocus();
        QTest::keyClick(window_.get(), Qt::Key_M);
        QCOMPARE(window_->mode(), ViewMode::Matte);
        QTest::keyClick(window_.get(), Qt::Key_C);
        QCOMPARE(window_->mode(), ViewMode::Colors);
        QTest::keyClick(window_.get(), Qt::Key_E);
        QCOMPARE(window_->mode(), ViewMode::Edges);
        QTest::keyClick(window_.get(), Qt::Key_B);
        QCOMPARE(window_->mode(), ViewMode::Beauty);
        QTest::keyClick(window_.get(), Qt::Key_H);
        QCOMPARE(window_->mode(), ViewMode::Highlight);
        const double fitted = canvas().zoom();
        QTest::keyClick(window_.get(), Qt::Key_Plus);
        QCOMPARE(canvas().zoom(), 2.0 * fitted);
        QTest::keyClick(window_.get(), Qt::Key_1);
        QCOMPARE(canvas().zoom(), 1.0);
        QVERIFY(!canvas().fitting());
        QTest::keyClick(window_.get(), Qt::Key_F);
        QVERIFY(canvas().fitting());
        QTest::keyClick(window_.get(), Qt::Key_BracketRight);
        QCOMPARE(window_->display_transform().exposure(), 0.5f);
        QTest::keyClick(window_.get(), Qt::Key_0);
        QCOMPARE(window_->display_transform().exposure(), 0.0f);
        QTest::keyClick(window_.get(), Qt::Key_R);
        QVERIFY(window_->remove_action()->isChecked());
        QTest::keyClick(window_.get(), Qt::Key_R);
        QVERIFY(!window_->remove_action()->isChecked());
        // Typing in the matte-list field types, it does not switch modes.
        window_->matte_list_field()->setFocus();
        window_->matte_list_field()->clear();
        QTest::keyClicks(window_->matte_list_field(), "M");
        QCOMPARE(window_->matte_list_field()->text(), QString("M"));
        QCOMPARE(window_->mode(), ViewMode::Highlight);
        window_->matte_list_field()->clear();
        window_->apply_matte_list();
    }

    void matte_list_field_has_the_cli_grammar() {
        QLineEdit* field = window_->matte_list_field();
        field->clear();
        field->setFocus();
        QTest::keyClicks(field, "\"unclosed");
        QVERIFY2(window_->matte_list_status()->text().startsWith("matte list:"),
                 qPrintable(window_->matte_list_status()->text()));
        QTest::keyClick(field, Qt::Key_Return);
        QCOMPARE(window_->model().matte_list(), std::string());  // kept
        QVERIFY(window_->matte_list_status()->text().startsWith("matte list:"));

        field->clear();
        QTest::keyClicks(field, "\"has_\\*_asterisk\", sphere_*");
        QTest::keyClick(field, Qt::Key_Return);
        QCOMPARE(window_->model().matte_list(), std::string("\"has_\\*_asterisk\", sphere_*"));
        QCOMPARE(window_->model().selection().size(), std::size_t{2});
        QCOMPARE(window_->matte_list_status()->text(), QString("2 IDs selected"));
        QVERIFY(std::abs(matte_sum(*window_) - (kAsteriskSum + kSphereSum)) < kSumTolerance);

        // Typing applies after a pause, without Return.
        field->clear();
        QTest::keyClicks(field, "*Rect*");
        QTRY_COMPARE(window_->model().matte_list(), std::string("*Rect*"));
        QCOMPARE(window_->model().selection().size(), std::size_t{2});

        // A pick keeps the patterns, unexpanded.
        click(canvas(), kSphereX, kPickY);
        QCOMPARE(field->text(), QString("*Rect*, \"sphere_\\?_2\""));
    }

    void manifest_tree_searches_and_checks() {
        window_->matte_list_field()->clear();
        window_->apply_matte_list();
        ManifestPanel* panel = window_->manifest_panel();
        ManifestTreeModel* tree = panel->tree();
        // No separator in these names: a flat tree. Every name is in the frame.
        QCOMPARE(tree->rowCount(), 7);
        QCOMPARE(panel->summary_text(), QString("7 names, 7 in this frame, no collisions"));
        QVERIFY(!panel->visible_switch()->isChecked());  // 1,000 names or fewer
        QTest::keyClicks(panel->search(), "RECT");
        QCOMPARE(tree->rowCount(), 4);
        QCOMPARE(panel->summary_text(), QString("7 names, 7 in this frame, 4 found, no collisions"));
        panel->search()->clear();
        QCOMPARE(tree->rowCount(), 7);

        const QModelIndex sphere = tree->index_of(*tree->outline()->tree().find("sphere_?_2"));
        QVERIFY(sphere.isValid());
        QCOMPARE(sphere.data(Qt::EditRole).toString(), QString("sphere_?_2"));
        QCOMPARE(sphere.data(Qt::CheckStateRole).toInt(), int(Qt::Unchecked));
        QCOMPARE(tree->index(sphere.row(), ManifestTreeModel::IdColumn).data().toString(),
                 QString::fromStdString(id_to_hex(id_from_name("sphere_?_2"))));
        QVERIFY(tree->setData(sphere, Qt::Checked, Qt::CheckStateRole));
        QCOMPARE(window_->matte_list_field()->text(), QString(kSphereList));
        QCOMPARE(sphere.data(Qt::CheckStateRole).toInt(), int(Qt::Checked));
        QVERIFY(std::abs(matte_sum(*window_) - kSphereSum) < kSumTolerance);
        // A pick checks the name too, and makes its row current.
        click(canvas(), kAsteriskX, kPickY);
        for (int r = 0; r < tree->rowCount(); ++r) {
            const QModelIndex i = tree->index(r, ManifestTreeModel::NameColumn);
            const bool selected = i.data(Qt::EditRole).toString() == "sphere_?_2" ||
                                  i.data(Qt::EditRole).toString() == "has_*_asterisk";
            QCOMPARE(i.data(Qt::CheckStateRole).toInt(), int(selected ? Qt::Checked : Qt::Unchecked));
        }
        QCOMPARE(panel->view()->currentIndex().data(Qt::EditRole).toString(), QString("has_*_asterisk"));
        QVERIFY(tree->setData(sphere, Qt::Unchecked, Qt::CheckStateRole));
        QCOMPARE(window_->matte_list_field()->text(), QString(kAsteriskList));
    }

    void collisions_are_shown() {
        QTemporaryDir dir;
        const QString path = dir.filePath("collision.exr");
        write_collision(path.toStdString());
        auto w = make_window();
        QVERIFY(open_and_wait(*w, path));
        ManifestPanel* panel = w->manifest_panel();
        const QString shared =
            QString::fromStdString(id_to_hex(id_from_name("flowerA.flowerA_stem.:2841")));
        QCOMPARE(panel->summary_text(),
                 "3 names, 3 in this frame, 1 collision:\nflowerA.flowerA_stem.:2841, plant.smallLeaf2.:133 share " +
                     shared);
        ManifestTreeModel* tree = panel->tree();
        const QModelIndex flower = tree->index_of(*tree->outline()->tree().find("flowerA.flowerA_stem.:2841"));
        QCOMPARE(flower.data().toString(), QString(":2841  (collision)"));
        QVERIFY(flower.data(Qt::ToolTipRole).toString().contains("plant.smallLeaf2.:133"));
        const QModelIndex ground = tree->index_of(*tree->outline()->tree().find("ground"));
        QCOMPARE(ground.data().toString(), QString("ground"));
        // Both names show under the cursor.
        QVERIFY(w->model().readout(1, 0).text().find(
                    "flowerA.flowerA_stem.:2841 | plant.smallLeaf2.:133") != std::string::npos);
    }

    void type_chooser_for_several_types() {
        // One type is shown too (there is nothing to choose).
        QVERIFY(window_->type_chooser_action()->isVisible());
        QCOMPARE(window_->type_chooser()->count(), 1);
        QCOMPARE(window_->type_chooser()->currentText(), QString("uCryptoWildcard"));
        QVERIFY(!window_->type_chooser()->isEnabled());
        auto w = make_window();
        QVERIFY(open_and_wait(*w, QString::fromStdString(kMultichannel.string())));
        QVERIFY(w->type_chooser_action()->isVisible());
        QVERIFY(w->type_chooser()->isEnabled());
        QCOMPARE(w->type_chooser()->count(), 3);
        // The first view: the type with the most names, an *Object* one (not crypto_asset,
        // whose one name has a black palette colour).
        QCOMPARE(w->type_chooser()->currentText(), QString("crypto_object"));
        QCOMPARE(w->manifest_panel()->tree()->outline()->manifest()->size(), std::size_t{407});
        // Every name is under /obj: the tree opens down to where it branches.
        const QModelIndex obj = w->manifest_panel()->tree()->index(0, 0);
        QCOMPARE(obj.data().toString(), QString("/obj"));
        QCOMPARE(w->manifest_panel()->tree()->rowCount(), 1);
        QVERIFY(w->manifest_panel()->view()->isExpanded(obj));
        QCOMPARE(w->set_type("crypto_asset"), QString());
        QCOMPARE(w->model().type(), std::string("crypto_asset"));
        QCOMPARE(w->type_chooser()->currentText(), QString("crypto_asset"));
        QCOMPARE(w->set_type("crypto_object"), QString());
        QCOMPARE(w->model().type(), std::string("crypto_object"));
        // An unknown type (--layer typo) keeps the current one and says what there is.
        QVERIFY(w->set_type("crypto_typo").contains("crypto_asset, crypto_material, crypto_object"));
        QCOMPARE(w->model().type(), std::string("crypto_object"));
        QVERIFY(!w->loading());
        QVERIFY2(w->statusBar()->currentMessage().contains(
                     "crypto_asset, crypto_material, crypto_object"),
                 qPrintable(w->statusBar()->currentMessage()));
    }

    void a_screenshot_window_reads_only_the_type_it_shows() {
        // What --screenshot --layer crypto_material --mode matte sets up (main.cpp).
        MainWindow::Options options = window_options();
        options.progressive = LoadRequest::Progressive::Never;
        options.scope = LoadRequest::Scope::Shown;
        options.image_channels = false;
        options.type = "crypto_material";
        MainWindow w(options);
        w.set_mode(ViewMode::Matte, true);
        QVERIFY(open_and_wait(w, QString::fromStdString(kMultichannel.string())));
        QCOMPARE(w.model().type(), std::string("crypto_material"));
        QCOMPARE(w.model().frame()->cryptomattes.size(), std::size_t{1});
        QVERIFY(w.model().frame()->image.channels.empty());
        QCOMPARE(w.type_chooser()->count(), 3);  // every type of the file, as always
        QCOMPARE(w.set_type("crypto_material"), QString());  // --layer, applied after the load
        QCOMPARE(w.manifest_panel()->tree()->outline()->manifest()->size(), std::size_t{4});
        QVERIFY(w.canvas()->has_image());
        QVERIFY(!w.loading());
    }

    void each_type_keeps_its_own_matte_list() {
        auto w = make_window();
        QVERIFY(open_and_wait(*w, QString::fromStdString(kMultichannel.string())));
        w->matte_list_field()->setText(QStringLiteral("/obj/instance1:instances:1*"));
        w->apply_matte_list();
        const auto object_ids = w->model().selection().size();
        QVERIFY(object_ids > 10);
        // Another type starts with its own (empty) list, never the other's hashed against it.
        QCOMPARE(w->set_type("crypto_material"), QString());
        QCOMPARE(w->matte_list_field()->text(), QString());
        QCOMPARE(w->model().selection().size(), 0u);
        w->matte_list_field()->setText(QStringLiteral("*"));
        w->apply_matte_list();
        QCOMPARE(w->model().selection().size(), 4u);
        // Back: each list is where it was left.
        QCOMPARE(w->set_type("crypto_object"), QString());
        QCOMPARE(w->matte_list_field()->text(), QStringLiteral("/obj/instance1:instances:1*"));
        QCOMPARE(w->model().selection().size(), object_ids);
        QCOMPARE(w->set_type("crypto_material"), QString());
        QCOMPARE(w->matte_list_field()->text(), QStringLiteral("*"));
    }

    void a_black_beauty_opens_in_the_preview_colours() {
        // cornellBox's R, G, B are all 0: Highlight would show a black canvas.
        auto w = make_window();
        w->set_mode(ViewMode::Highlight);
        QVERIFY(open_and_wait(*w, kCornellPath));
        QCOMPARE(w->mode(), ViewMode::Colors);
        QCOMPARE(w->model().beauty_problem(), std::string("the beauty (R, G, B) is black"));
        QVERIFY2(w->statusBar()->currentMessage().startsWith(
                     "cornellBox_CryptoWildcard.0001.exr: the beauty (R, G, B) is black, so it opens in Preview colours"),
                 qPrintable(w->statusBar()->currentMessage()));
        QVERIFY(w->canvas()->image().pixel(kSphereX, kPickY) != 0xff000000u);
        // The beauty chooser offers the file's colour layers: R, G, B and its AOVs.
        QVERIFY(w->beauty_chooser_action()->isVisible());
        QCOMPARE(w->beauty_chooser()->itemText(0), QString("R, G, B"));
        QCOMPARE(w->beauty_chooser()->count(), 10);  // R, G, B; DR, GI, SSS, diffuse, ...
        QVERIFY(w->set_beauty("diffuse"));
        QCOMPARE(w->model().beauty()->rgb[0], std::string("diffuse.R"));
        w->set_mode(ViewMode::Beauty);
        QVERIFY(w->canvas()->image().pixel(kAsteriskX, kPickY) != 0xff000000u);  // diffuse.R 0.3

        // --mode beauty is kept, black or not.
        auto asked = make_window();
        asked->set_mode(ViewMode::Beauty, true);
        QVERIFY(open_and_wait(*asked, kCornellPath));
        QCOMPARE(asked->mode(), ViewMode::Beauty);
    }

    void half_ranks_whose_ids_overflowed_show_the_beauty_and_why() {
        // As Karma's 16-bit file: the hash of /cube1 rounds to an infinite half.
        QTemporaryDir dir;
        const std::filesystem::path path = dir.filePath(QStringLiteral("half.exr")).toStdString();
        cryptomatte::test::SyntheticExr spec;
        spec.rank_type = Imf::HALF;
        spec.extra_channels = {"R", "G", "B"};
        spec.extra_value = 0.25f;
        spec.pixel = [](int x, int) {
            return x < 4 ? cryptomatte::test::RankList{{id_from_name("/cube1"), 1.0f}} : cryptomatte::test::RankList{};
        };
        spec.with_metadata("{\"/cube1\":\"" + id_to_hex(id_from_name("/cube1")) + "\"}");
        cryptomatte::test::write_exr(path, spec);

        auto w = make_window();
        w->set_mode(ViewMode::Colors);
        QVERIFY(open_and_wait(*w, QString::fromStdString(path.string())));
        QCOMPARE(w->model().state(), ImageModel::State::Ready);
        QVERIFY(!w->model().loaded_type());
        const QString notice = QString::fromStdString(
            path.string() + ": CryptoObject: the IDs overflowed in half floats and cannot be recovered; re-render with "
                            "32-bit ranks");
        QCOMPARE(QString::fromStdString(w->model().notice()), notice);
        QCOMPARE(w->canvas()->notice(), notice);
        QVERIFY(w->canvas()->message().isEmpty());
        QCOMPARE(w->statusBar()->currentMessage(), "Warning: " + notice);
        // Not refused: the beauty is on screen (0.25 grey), whatever mode was asked for.
        QVERIFY(w->canvas()->has_image());
        const QRgb grey = w->canvas()->image().pixel(1, 1);
        QVERIFY2(qRed(grey) > 60 && qRed(grey) == qGreen(grey) && qGreen(grey) == qBlue(grey), qPrintable(QString::number(grey, 16)));
        QCOMPARE(w->mode_note()->text(), QString("no ranks: showing Beauty"));
        // The notice goes with the next file.
        QVERIFY(open_and_wait(*w, kCornellPath));
        QVERIFY(w->canvas()->notice().isEmpty());
        QVERIFY(w->model().loaded_type());
    }

    void half_ranks_whose_ids_survived_are_decoded_with_the_warning() {
        // 0.5 is exact in a half float: a manifest that names it keeps its matte.
        QTemporaryDir dir;
        const std::filesystem::path path = dir.filePath(QStringLiteral("half_ok.exr")).toStdString();
        cryptomatte::test::SyntheticExr spec;
        spec.rank_type = Imf::HALF;
        spec.pixel = [](int x, int) {
            return x < 4 ? cryptomatte::test::RankList{{id_from_float(0.5f), 1.0f}} : cryptomatte::test::RankList{};
        };
        spec.with_metadata("{\"exact\":\"3f000000\"}");
        cryptomatte::test::write_exr(path, spec);
        auto w = make_window();
        QVERIFY(open_and_wait(*w, QString::fromStdString(path.string())));
        QVERIFY(w->model().loaded_type());
        QVERIFY(w->canvas()->notice().isEmpty());
        w->matte_list_field()->setText(QStringLiteral("exact"));
        w->apply_matte_list();
        QCOMPARE(matte_sum(*w), 4.0 * 6.0);
        const auto warnings = w->model().warnings();
        QVERIFY(std::any_of(warnings.begin(), warnings.end(), [](const std::string& t) {
            return t.find("rank channels are half float; IDs may not match") != std::string::npos;
        }));
    }

    void blender_multilayer_beauty_is_found() {
        QTemporaryDir dir;
        const std::filesystem::path file = std::filesystem::path(dir.path().toStdString()) / "blender.exr";
        write_blender_multilayer(file);
        auto w = make_window();
        w->set_mode(ViewMode::Beauty);
        QVERIFY(open_and_wait(*w, QString::fromStdString(file.string())));
        QCOMPARE(w->model().type(), std::string("ViewLayer.CryptoObject"));
        QVERIFY(w->model().has_beauty());
        QCOMPARE(w->model().beauty()->label(), std::string("ViewLayer.Combined"));
        QCOMPARE(w->mode(), ViewMode::Beauty);  // a real beauty: no fallback
        QVERIFY(w->mode_note()->text().isEmpty());
        const QRgb combined = w->canvas()->image().pixel(2, 2);
        QVERIFY(qRed(combined) > qGreen(combined) && qGreen(combined) > qBlue(combined));
        const std::string readout = w->model().readout(2, 2).text();
        QVERIFY2(readout.find("R 0.5000") != std::string::npos, readout.c_str());
        QCOMPARE(w->beauty_chooser()->count(), 2);
        QVERIFY(w->set_beauty("ViewLayer.DiffCol"));
        const QRgb diffuse = w->canvas()->image().pixel(2, 2);
        QCOMPARE(qRed(diffuse), qBlue(diffuse));
        QVERIFY(!w->set_beauty("ViewLayer.Nothing"));
    }

    void outline_mode_draws_the_selection_edge() {
        auto w = make_window();
        QVERIFY(open_and_wait(*w, kCornellPath));
        w->canvas()->setFixedSize(960, 540);
        w->canvas()->fit();
        w->matte_list_field()->setText(kSphereList);
        w->apply_matte_list();
        w->set_mode(ViewMode::Outline);
        QCOMPARE(w->renderer().effective_mode(), ViewMode::Outline);
        // Inside the sphere, the palette as Colors draws it without a selection; on its edge,
        // black or white.
        const FloatImage matte = w->model().matte();
        int edge = kSphereX;
        while (matte.at(edge + 1, kPickY) >= 0.5f) ++edge;
        const QImage shown = w->canvas()->image();
        const QRgb at_edge = shown.pixel(edge, kPickY);
        QVERIFY2(at_edge == 0xff000000u || at_edge == 0xffffffffu, qPrintable(QString::number(at_edge, 16)));
        const QRgb outside = shown.pixel(edge + 1, kPickY);
        QVERIFY(outside == 0xff000000u || outside == 0xffffffffu);
        const QRgb inside = shown.pixel(kSphereX, kPickY);
        w->matte_list_field()->clear();
        w->apply_matte_list();
        w->set_mode(ViewMode::Colors);
        QCOMPARE(w->canvas()->image().pixel(kSphereX, kPickY), inside);
    }

    void a_selection_that_matches_nothing_is_a_warning() {
        window_->matte_list_field()->setText(QStringLiteral("nothing*"));
        window_->apply_matte_list();
        const QString status = window_->matte_list_status()->text();
        QVERIFY2(status.contains("Warning: ") && status.contains("nothing*"), qPrintable(status));
        QVERIFY(window_->matte_list_status()->styleSheet().contains("#e0a030"));
        window_->matte_list_field()->clear();
        window_->apply_matte_list();
        QVERIFY(!window_->matte_list_status()->text().contains("Warning"));
    }

    void a_name_a_typo_away_suggests_the_manifest_name() {
        window_->matte_list_field()->setText(QStringLiteral("has_n_asteriks"));
        window_->apply_matte_list();
        QVERIFY2(window_->matte_list_status()->text().endsWith(
                     "Warning: has_n_asteriks is not in the manifest; selecting its hash <7.14803590072e-24>; did "
                     "you mean has_n_asterisk?"),
                 qPrintable(window_->matte_list_status()->text()));
        window_->matte_list_field()->clear();
        window_->apply_matte_list();
    }

    void hovering_keeps_the_layout_still() {
        auto w = make_window();
        w->resize(1200, 800);
        w->show();
        QVERIFY(QTest::qWaitForWindowExposed(w.get()));
        QVERIFY(open_and_wait(*w, QString::fromStdString(kMultichannel.string())));
        QApplication::processEvents();
        const QRect canvas_before = w->canvas()->geometry();
        const QRect readout_before = w->readout_label()->geometry();
        // The pixel with the longest readout: six ranks of long /obj/... names.
        QPoint longest;
        std::size_t length = 0;
        for (int y = 0; y < 128; y += 4)
            for (int x = 0; x < 128; x += 4)
                if (const std::size_t n = w->model().readout(x, y).text().size(); n > length) {
                    length = n;
                    longest = QPoint(x, y);
                }
        w->canvas()->set_hovered_pixel(longest);  // as a hover does (the mouse is tested above)
        QApplication::processEvents();
        QVERIFY2(w->readout_label()->text().contains("/obj/"), qPrintable(w->readout_label()->text()));
        QCOMPARE(w->canvas()->geometry(), canvas_before);
        QCOMPARE(w->readout_label()->geometry(), readout_before);
    }

    void export_suggests_the_file_stem_and_type() {
        QCOMPARE(window_->suggested_export_path(),
                 QString::fromStdString((kSamples / "cornellBox_CryptoWildcard.0001_uCryptoWildcard.exr").string()));
    }

    void broken_files_show_the_error() {
        auto w = make_window();
        w->show();
        const QString readme = QString::fromStdString(
            (std::filesystem::path(CRYPTOMATTE_SOURCE_DIR) / "README.md").string());
        QVERIFY(open_and_wait(*w, readme));
        QCOMPARE(w->model().state(), ImageModel::State::Failed);
        QCOMPARE(w->canvas()->message(), readme + ": not an OpenEXR file");
        QVERIFY(!w->canvas()->has_image());
        click(*w->canvas(), 5, 5);  // nothing to pick, nothing breaks
        const QString missing = QString::fromStdString(
            (std::filesystem::path(CRYPTOMATTE_SOURCE_DIR) / "no_such.exr").string());
        QVERIFY(open_and_wait(*w, missing));
        QCOMPARE(w->canvas()->message(), missing + ": no such file");
        QVERIFY(open_and_wait(*w, "/nonexistent/shot.####.exr"));
        QVERIFY(w->canvas()->message().startsWith("/nonexistent/shot.####.exr"));
        // A load superseded by a failure never shows up afterwards.
        w->open(kCornellPath);
        w->open("/nonexistent/shot.####.exr");
        QTest::qWait(1000);
        QVERIFY(w->canvas()->message().startsWith("/nonexistent/shot.####.exr"));
        QVERIFY(!w->canvas()->has_image());
        QCOMPARE(w->model().state(), ImageModel::State::Failed);
        // A good file afterwards clears the message.
        QVERIFY(open_and_wait(*w, kCornellPath));
        QVERIFY(w->canvas()->message().isEmpty());
        QVERIFY(w->canvas()->has_image());
    }

    void sequences_get_a_frame_slider() {
        QTemporaryDir dir;
        const std::filesystem::path folder = dir.path().toStdString();
        write_sequence(folder);
        auto w = make_window();
        QVERIFY(open_and_wait(*w, QString::fromStdString((folder / "shot.####.exr").string())));
        QVERIFY(w->frame_toolbar()->isVisibleTo(w.get()));
        QCOMPARE(w->frame_slider()->maximum(), 1);
        w->matte_list_field()->setText("obj_*");
        w->apply_matte_list();
        QCOMPARE(w->model().selection(), IdSet{id_from_name("obj_a1")});

        QSignalSpy finished(w.get(), &MainWindow::load_finished);
        w->frame_slider()->setValue(1);
        QVERIFY(finished.count() > 0 || finished.wait(60000));  // at once when decoded ahead
        QCOMPARE(w->frame_index(), 1);
        QCOMPARE(w->model().path().filename().string(), std::string("shot.0002.exr"));
        QCOMPARE(w->matte_list_field()->text(), QString("obj_*"));
        QCOMPARE(w->model().selection(), IdSet{id_from_name("obj_a2")});
        QCOMPARE(matte_sum(*w), 64.0);
        QVERIFY(w->windowTitle().startsWith("shot.0002.exr (frame 2 of 1-2)"));

        // Scrubbing supersedes: only the last frame asked for ends up shown.
        w->show_frame(0);
        w->show_frame(1);
        w->show_frame(0);
        QTRY_VERIFY_WITH_TIMEOUT(!w->loading(), 60000);
        QCOMPARE(w->model().path().filename().string(), std::string("shot.0001.exr"));
        QCOMPARE(w->model().selection(), IdSet{id_from_name("obj_a1")});

        // Opening one frame of it gives the sequence, at that frame.
        auto v = make_window();
        QVERIFY(open_and_wait(*v, QString::fromStdString((folder / "shot.0002.exr").string())));
        QCOMPARE(v->frame_index(), 1);
        QVERIFY(v->source().is_sequence());
        QVERIFY(!window_->frame_toolbar()->isVisibleTo(window_.get()));
    }

    void missing_frames_are_marked_and_said() {
        QTemporaryDir dir;
        const std::filesystem::path folder = dir.path().toStdString();
        write_sequence(folder);
        std::filesystem::copy_file(folder / "shot.0002.exr", folder / "shot.0004.exr");  // 3 is missing
        auto w = make_window();
        QVERIFY(open_and_wait(*w, QString::fromStdString((folder / "shot.####.exr").string())));
        QCOMPARE(w->frame_slider()->maximum(), 3);  // frames 1 to 4, the gap included
        QCOMPARE(w->frame_marks()->missing(), (std::vector<bool>{false, false, true, false}));
        QCOMPARE(w->frame_label()->text(), QString("1 of 1-4"));

        w->show_frame(2);
        const QString missing = QString::fromStdString((folder / "shot.0003.exr").string());
        QCOMPARE(w->canvas()->message(), "frame 3 is missing: " + missing + " is not on disk");
        QCOMPARE(w->statusBar()->currentMessage(), w->canvas()->message());
        QCOMPARE(w->frame_label()->text(), QString("3 of 1-4, missing"));
        QVERIFY(w->windowTitle().startsWith("shot.0003.exr (frame 3 of 1-4, missing)"));
        QCOMPARE(w->model().state(), ImageModel::State::Failed);

        // The next frame loads as usual, with the type kept.
        QSignalSpy finished(w.get(), &MainWindow::load_finished);
        w->show_frame(3);
        QVERIFY(finished.count() > 0 || finished.wait(60000));
        QTRY_VERIFY_WITH_TIMEOUT(!w->loading(), 60000);
        QCOMPARE(w->model().state(), ImageModel::State::Ready);
        QVERIFY(w->canvas()->message().isEmpty());
        QCOMPARE(w->model().type(), std::string("CryptoObject"));
    }

    void playback_advances_frames_from_the_cache_and_loops() {
        QTemporaryDir dir;
        const std::filesystem::path folder = dir.path().toStdString();
        write_sequence(folder);
        std::filesystem::copy_file(folder / "shot.0001.exr", folder / "shot.0003.exr");
        std::filesystem::copy_file(folder / "shot.0002.exr", folder / "shot.0004.exr");
        auto w = make_window();
        w->show();
        QVERIFY(open_and_wait(*w, QString::fromStdString((folder / "shot.####.exr").string())));
        // Every frame is decoded ahead, in the background, and marked.
        QTRY_COMPARE_WITH_TIMEOUT(w->frame_cache().cached(), (std::vector<bool>(4, true)), 60000);
        QTRY_COMPARE_WITH_TIMEOUT(w->frame_marks()->cached(), (std::vector<bool>(4, true)), 5000);
        QVERIFY(w->frame_cache().bytes() > 0);

        w->set_fps(50);
        QTest::keyClick(w.get(), Qt::Key_Space);  // play
        QVERIFY(w->playing());
        QVERIFY(w->play_action()->isChecked());
        // Past the last frame and round again: at least 6 frames, so the loop wrapped.
        QTRY_VERIFY_WITH_TIMEOUT(w->frames_played() >= 6, 20000);
        QVERIFY(w->playing());
        QTest::keyClick(w.get(), Qt::Key_Space);  // pause
        QVERIFY(!w->playing());
        const int paused_at = w->frame_index();
        QTest::qWait(100);
        QCOMPARE(w->frame_index(), paused_at);
        // Each frame shown is its own: the matte list resolves per frame.
        w->matte_list_field()->setText("obj_*");
        w->apply_matte_list();
        w->show_frame(0);
        QCOMPARE(w->model().selection(), IdSet{id_from_name("obj_a1")});
        w->show_frame(1);  // from the cache: no load
        QVERIFY(!w->loading());
        QCOMPARE(w->model().selection(), IdSet{id_from_name("obj_a2")});

        // Without the loop, playback stops on the last frame.
        w->set_loop(false);
        w->show_frame(2);
        w->set_playing(true);
        QTRY_VERIFY_WITH_TIMEOUT(!w->playing(), 20000);
        QCOMPARE(w->frame_index(), 3);
    }

    void drag_and_drop_opens() {
        auto w = make_window();
        w->show();
        QMimeData mime;
        mime.setUrls({QUrl::fromLocalFile(QString::fromStdString(kMultichannel.string()))});
        QDragEnterEvent enter(QPoint(10, 10), Qt::CopyAction, &mime, Qt::LeftButton,
                              Qt::NoModifier);
        QApplication::sendEvent(w.get(), &enter);
        QVERIFY(enter.isAccepted());
        QSignalSpy finished(w.get(), &MainWindow::load_finished);
        QDropEvent drop(QPointF(10, 10), Qt::CopyAction, &mime, Qt::LeftButton, Qt::NoModifier);
        QApplication::sendEvent(w.get(), &drop);
        QVERIFY(finished.wait(60000));
        QCOMPARE(w->model().path(), kMultichannel);

        QMimeData text;
        text.setText("not a file");
        QDragEnterEvent refused(QPoint(10, 10), Qt::CopyAction, &text, Qt::LeftButton,
                                Qt::NoModifier);
        refused.setAccepted(false);
        QApplication::sendEvent(w.get(), &refused);
        QVERIFY(!refused.isAccepted());
    }

    void export_and_clipboard() {
        window_->matte_list_field()->setText(kBothList);
        window_->apply_matte_list();
        QTemporaryDir dir;
        const QString exr = dir.filePath("matte.exr");
        QCOMPARE(window_->export_matte(exr), QString());
        QVERIFY(std::abs(read_image(exr.toStdString()).sum() - (kAsteriskSum + kSphereSum)) <
                kSumTolerance);
        QCOMPARE(window_->export_matte(kCornellPath).isEmpty(), false);  // never over the input
        // A missing folder is made (as the CLI does); one a file is in the way of is an error.
        QCOMPARE(window_->export_matte(dir.filePath("no/such/folder/m.png")), QString());
        QVERIFY(QFileInfo::exists(dir.filePath("no/such/folder/m.png")));
        QVERIFY(window_->export_matte(exr + "/sub/m.png").contains("cannot make the output folder"));
        window_->copy_matte_list();
        QCOMPARE(QApplication::clipboard()->text(), QString(kBothList));
        // A confirmation, which goes after a few seconds.
        QCOMPARE(window_->statusBar()->currentMessage(), QString("Matte list copied"));
        QTRY_VERIFY_WITH_TIMEOUT(window_->statusBar()->currentMessage().isEmpty(), 8000);

        // The same selection as a gizmo, in Nuke's paste format (the CLI's names --nuke-node).
        window_->copy_node_action()->trigger();
        QCOMPARE(QApplication::clipboard()->text(),
                 QString::fromStdString(nuke_cryptomatte_node("uCryptoWildcard", kBothList)));
        QVERIFY(QApplication::clipboard()->text().contains(
            QStringLiteral(" matteList \"\\\"has_\\\\*_asterisk\\\", \\\"sphere_\\\\?_2\\\"\"\n")));
        QVERIFY(window_->statusBar()->currentMessage().startsWith("Nuke node copied"));
    }

    void a_missing_beauty_is_never_offered() {
        // No beauty at all: the status must not say B shows it.
        QTemporaryDir dir;
        write_sequence(dir.path().toStdString());
        auto w = make_window();
        w->set_mode(ViewMode::Highlight);
        QVERIFY(open_and_wait(*w, dir.filePath(QStringLiteral("shot.0001.exr"))));
        QCOMPARE(w->mode(), ViewMode::Colors);
        QCOMPARE(w->statusBar()->currentMessage(), QString("shot.0001.exr: no beauty, so it opens in Preview colours"));
    }

    void a_long_selection_warning_is_shown_whole() {
        // A name of 150 characters with no spaces, missing from the manifest.
        const QString name = QStringLiteral("build://project/SHOT_NAME/GROUP_") + QString(100, QLatin1Char('x')) +
                             QStringLiteral("/leaf_012_the_end");
        auto w = make_window();
        w->resize(900, 700);
        w->show();
        QVERIFY(QTest::qWaitForWindowExposed(w.get()));
        QVERIFY(open_and_wait(*w, kCornellPath));
        w->matte_list_field()->setText(name);
        w->apply_matte_list();
        WrappedText* status = w->matte_list_status();
        QTRY_VERIFY(status->text().contains("Warning: "));
        QVERIFY(status->text().contains(name));
        QVERIFY(status->text().endsWith("is not in the manifest; selecting its hash " +
                                        QString::fromStdString(format_float_id(id_from_name(name.toStdString())))));
        // Every line fits the width, and the widget is as tall as all of them.
        QTRY_VERIFY(status->width() > 0);
        QVERIFY2(status->document()->idealWidth() <= status->viewport()->width() + 1,
                 qPrintable(QString("%1 > %2").arg(status->document()->idealWidth()).arg(status->viewport()->width())));
        QVERIFY(status->document()->lineCount() >= 1);
        QVERIFY(status->height() >= status->text_height());
        QVERIFY(status->text_height() > 3 * status->fontMetrics().lineSpacing());
    }

    void the_pixel_panel_at_900_pixels_shows_every_rank() {
        // Six ranks: one long name, then IDs no manifest names (shown as <float>).
        QTemporaryDir dir;
        const std::filesystem::path path = dir.filePath(QStringLiteral("ranks.exr")).toStdString();
        const std::string long_name = "build://project/SHOT_NAME/GROUP_" + std::string(60, 'x') + "/leaf_012_the_end";
        {
            const Box box{0, 0, 15, 7};
            RankImage ranks(box, box, 6);
            Manifest manifest;
            manifest.add(long_name, id_from_name(long_name));
            const float coverages[] = {0.3f, 0.2f, 0.15f, 0.15f, 0.1f, 0.1f};
            for (std::size_t r = 0; r < 6; ++r)
                for (std::size_t i = 0; i < ranks.plane_size(); ++i) {
                    ranks.ids(r)[i] = id_to_float(r == 0 ? id_from_name(long_name) : id_from_name("unnamed" + std::to_string(r)));
                    ranks.coverages(r)[i] = coverages[r];
                }
            write_cryptomatte_exr(path, {make_loaded_type("CryptoObject", std::move(ranks), std::move(manifest))});
        }
        auto w = make_window();
        w->resize(900, 700);
        w->show();
        QVERIFY(QTest::qWaitForWindowExposed(w.get()));
        QVERIFY(open_and_wait(*w, QString::fromStdString(path.string())));
        QApplication::processEvents();
        w->canvas()->set_hovered_pixel(QPoint(3, 3));  // as a hover does (the mouse is tested above)
        QApplication::processEvents();
        QLabel* panel = w->readout_label();
        const QString text = panel->text();
        QVERIFY2(text.count("\nrank ") == 6, qPrintable(text));
        for (int r = 1; r < 6; ++r)
            QVERIFY2(text.contains(QString::fromStdString(format_float_id(id_from_name("unnamed" + std::to_string(r))))),
                     qPrintable(text));
        // The long name is cut in the middle: both its ends show.
        const QString first = text.split('\n').at(2);
        QVERIFY2(first.contains(QStringLiteral("  build://")) && first.endsWith(QStringLiteral("_the_end")) &&
                     first.contains(QChar(0x2026)),
                 qPrintable(text));
        const QFontMetrics metrics(panel->font());
        const int room = panel->contentsRect().width() - 2 * panel->margin();
        for (const QString& line : text.split('\n'))
            QVERIFY2(metrics.horizontalAdvance(line) <= room, qPrintable(line + QString(" > %1 px").arg(room)));
        QVERIFY(metrics.lineSpacing() * text.count('\n') < panel->contentsRect().height());
    }

    void long_names_are_cut_in_the_middle_in_the_manifest() {
        auto* view = window_->manifest_panel()->findChild<QTreeView*>();
        QVERIFY(view);
        QCOMPARE(view->textElideMode(), Qt::ElideMiddle);
        const QString name = QStringLiteral("build://project/") + QString(200, QLatin1Char('y')) + QStringLiteral("/end");
        QCOMPARE(elide_middle(name, kTooltipChars).size(), kTooltipChars);
        QVERIFY(elide_middle(name, kTooltipChars).startsWith("build://project/"));
        QVERIFY(elide_middle(name, kTooltipChars).endsWith("/end"));
        QCOMPARE(elide_middle(QStringLiteral("short"), kTooltipChars), QString("short"));
        // The tooltip of a row: its ID and the name, then what the frame shows of it.
        const QModelIndex row = view->model()->index(0, 0);
        const QString tip = row.data(Qt::ToolTipRole).toString();
        QVERIFY2(tip.section('\n', 0, 0).endsWith(row.data(Qt::EditRole).toString()), qPrintable(tip));
        QVERIFY2(tip.section('\n', 1, 1).endsWith(" pixels, area 51411.45, top rank in 52520"), qPrintable(tip));
    }

    void the_highlight_shows_on_yellow_objects() {
        // A yellow beauty (1, 1, 0): tinting toward yellow would change nothing.
        QTemporaryDir dir;
        const std::filesystem::path path = dir.filePath(QStringLiteral("yellow.exr")).toStdString();
        {
            const Box box{0, 0, 7, 5};
            RankImage ranks(box, box, 1);
            Manifest manifest;
            manifest.add("lemon", id_from_name("lemon"));
            manifest.add("banana", id_from_name("banana"));
            for (int y = box.ymin; y <= box.ymax; ++y)
                for (int x = box.xmin; x <= box.xmax; ++x) {
                    ranks.ids(0)[ranks.index(x, y)] = id_to_float(id_from_name(x < 4 ? "lemon" : "banana"));
                    ranks.coverages(0)[ranks.index(x, y)] = 1.0f;
                }
            FloatImage beauty(box, box, {"R", "G", "B"});
            std::fill_n(beauty.plane(0), beauty.plane_size(), 1.0f);
            std::fill_n(beauty.plane(1), beauty.plane_size(), 1.0f);
            write_cryptomatte_exr(path, {make_loaded_type("CryptoObject", std::move(ranks), std::move(manifest))}, &beauty);
        }
        auto w = make_window();
        QVERIFY(open_and_wait(*w, QString::fromStdString(path.string())));
        w->set_mode(ViewMode::Beauty);
        const QRgb plain = w->canvas()->image().pixel(1, 1);
        QVERIFY2(qRed(plain) > 200 && qGreen(plain) > 200 && qBlue(plain) < 40, qPrintable(QString::number(plain, 16)));
        w->matte_list_field()->setText(QStringLiteral("lemon"));
        w->apply_matte_list();
        w->set_mode(ViewMode::Highlight);
        const QRgb selected = w->canvas()->image().pixel(1, 1);
        QVERIFY2(qBlue(selected) - qBlue(plain) > 100, qPrintable(QString::number(selected, 16)));
        QCOMPARE(w->canvas()->image().pixel(6, 1), plain);  // banana, not selected
    }

    void recent_files_and_settings() {
        QCOMPARE(window_->recent_files().front(), QFileInfo(kCornellPath).absoluteFilePath());
        {
            auto w = make_window(true);
            w->show();
            QVERIFY(open_and_wait(*w, QString::fromStdString(kMultichannel.string())));
            w->set_mode(ViewMode::Matte);
            w->set_exposure(1.5);
            w->close();
        }
        auto w = make_window(true);
        QCOMPARE(w->mode(), ViewMode::Matte);
        QCOMPARE(w->display_transform().exposure(), 1.5f);
        QCOMPARE(w->recent_files().front(), QString::fromStdString(kMultichannel.string()));
        QSettings().clear();
    }
};

QTEST_MAIN(TestViewerWindow)
#include "test_viewer_window.moc"
