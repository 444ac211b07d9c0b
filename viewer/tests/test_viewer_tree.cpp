// The manifest panel's tree, driven like a user on a small file of namespaced names: the
// hierarchy with each node's figures, sorting, the visible switch (and its default over 1,000
// names), check boxes that add a subtree and Ctrl ones that exclude it, a hovered row lighting
// its pixels, a pick revealing its name, search keeping parents, and separators that are set
// and remembered.
// moc reads this file: no raw string literals here (Qt 6.4 moc misparses them).
#include "window_helpers.h"

#include "app/manifest_panel.h"

#include <cryptomatte/writer.h>

#include <QAction>
#include <QCheckBox>
#include <QLineEdit>
#include <QSettings>
#include <QStandardPaths>
#include <QStatusBar>
#include <QStyle>
#include <QStyleOptionViewItem>
#include <QTemporaryDir>
#include <QTreeView>

#include <fmt/format.h>

using namespace cryptomatte;
using namespace cryptomatte::viewer;
using namespace cryptomatte::viewer::test;

namespace {

// 8x4 pixels. Left half, one name a pixel at full coverage:
//   row 0: /set/room/chair01/leg1 (x 0-1), /set/room/chair01/leg2 (x 2-3)
//   row 1: /set/room/lamp; row 2: chair01:seat; row 3: chair01:back
// Right half: /world/sky 0.8 over /set/room/lamp 0.2. /set/hidden is in the manifest only.
// So /set/room: 24 pixels, area 2 + 2 + 4 + 16 x 0.2 = 11.2, top rank in 8; /world: area 12.8.
void write_tree_file(const std::filesystem::path& path) {
    const Box box{0, 0, 7, 3};
    RankImage ranks(box, box, 2);
    Manifest manifest;
    for (const char* name : {"/set/room/chair01/leg1", "/set/room/chair01/leg2", "/set/room/lamp", "/set/hidden",
                             "chair01:seat", "chair01:back", "/world/sky"})
        manifest.add(name, id_from_name(name));
    const char* left[4][2] = {{"/set/room/chair01/leg1", "/set/room/chair01/leg2"},
                              {"/set/room/lamp", "/set/room/lamp"},
                              {"chair01:seat", "chair01:seat"},
                              {"chair01:back", "chair01:back"}};
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 8; ++x) {
            const std::size_t at = static_cast<std::size_t>(y) * 8 + x;
            if (x < 4) {
                ranks.ids(0)[at] = id_to_float(id_from_name(left[y][x / 2]));
                ranks.coverages(0)[at] = 1.0f;
            } else {
                ranks.ids(0)[at] = id_to_float(id_from_name("/world/sky"));
                ranks.coverages(0)[at] = 0.8f;
                ranks.ids(1)[at] = id_to_float(id_from_name("/set/room/lamp"));
                ranks.coverages(1)[at] = 0.2f;
            }
        }
    write_cryptomatte_exr(path, {make_loaded_type("CryptoObject", std::move(ranks), std::move(manifest))});
}

// 1,500 names, of which the frame shows two.
void write_large_manifest(const std::filesystem::path& path) {
    const Box box{0, 0, 3, 3};
    RankImage ranks(box, box, 1);
    Manifest manifest;
    for (int i = 0; i < 1500; ++i) {
        const std::string name = fmt::format("/bulk/item_{:04d}", i);
        manifest.add(name, id_from_name(name));
    }
    for (std::size_t i = 0; i < ranks.plane_size(); ++i) {
        ranks.ids(0)[i] = id_to_float(id_from_name(i < 8 ? "/bulk/item_0007" : "/bulk/item_1234"));
        ranks.coverages(0)[i] = 1.0f;
    }
    write_cryptomatte_exr(path, {make_loaded_type("CryptoObject", std::move(ranks), std::move(manifest))});
}

QStringList row_labels(const ManifestTreeModel& tree, const QModelIndex& parent = {}) {
    QStringList labels;
    for (int r = 0; r < tree.rowCount(parent); ++r) labels << tree.index(r, 0, parent).data().toString();
    return labels;
}

// Where a row's check box is, as the view's style lays it out.
QPoint check_box_pos(QTreeView* view, const QModelIndex& index) {
    QStyleOptionViewItem option;
    option.initFrom(view);
    option.rect = view->visualRect(index);
    option.features = QStyleOptionViewItem::HasCheckIndicator | QStyleOptionViewItem::HasDisplay;
    option.text = index.data().toString();
    option.index = index;
    return view->style()->subElementRect(QStyle::SE_ItemViewItemCheckIndicator, &option, view).center();
}

}  // namespace

class TestViewerTree : public QObject {
    Q_OBJECT

private:
    QTemporaryDir dir_;
    QString path_;
    std::unique_ptr<MainWindow> window_;

    ManifestPanel* panel() { return window_->manifest_panel(); }
    ManifestTreeModel* tree() { return panel()->tree(); }
    QModelIndex node(const char* path, int column = ManifestTreeModel::NameColumn) {
        const auto found = tree()->outline()->tree().find(path);
        return found ? tree()->index_of(*found, column) : QModelIndex();
    }
    QString field() { return window_->matte_list_field()->text(); }

private slots:
    void initTestCase() {
        QStandardPaths::setTestModeEnabled(true);
        QCoreApplication::setOrganizationName(QStringLiteral("cryptomatte-tests"));
        QCoreApplication::setApplicationName(QStringLiteral("test_viewer_tree"));
        QSettings().clear();
        path_ = dir_.filePath("tree.exr");
        write_tree_file(path_.toStdString());
        window_ = make_window();
        window_->resize(1200, 800);
        window_->show();
        QVERIFY(QTest::qWaitForWindowExposed(window_.get()));
        QVERIFY(open_and_wait(*window_, path_));
    }

    void init() {
        window_->matte_list_field()->clear();
        window_->apply_matte_list();
        panel()->set_filter(QString());
        panel()->set_visible_only(false);
        panel()->view()->sortByColumn(ManifestTreeModel::NameColumn, Qt::AscendingOrder);
        panel()->view()->collapseAll();
    }

    void the_tree_shows_the_hierarchy_with_the_frame_figures() {
        QCOMPARE(row_labels(*tree()), QStringList({"/set", "/world", "chair01"}));
        QCOMPARE(row_labels(*tree(), node("/set")), QStringList({"/hidden", "/room"}));
        QCOMPARE(row_labels(*tree(), node("/set/room")), QStringList({"/chair01", "/lamp"}));
        QCOMPARE(row_labels(*tree(), node("chair01")), QStringList({":back", ":seat"}));
        QCOMPARE(panel()->summary_text(), QString("7 names, 6 in this frame, no collisions"));
        // Names held, coverage area, top-rank pixels; the ID of a name.
        QCOMPARE(node("/set", ManifestTreeModel::NamesColumn).data().toString(), QString("4"));
        QCOMPARE(node("/set/room", ManifestTreeModel::NamesColumn).data().toString(), QString("3"));
        QCOMPARE(node("/set/room", ManifestTreeModel::AreaColumn).data().toString(), QString("11.2"));
        QCOMPARE(node("/set/room", ManifestTreeModel::TopColumn).data().toString(), QString("8"));
        QCOMPARE(node("/set/room/lamp", ManifestTreeModel::AreaColumn).data().toString(), QString("7.2"));
        QCOMPARE(node("/set/room/lamp", ManifestTreeModel::TopColumn).data().toString(), QString("4"));
        QCOMPARE(node("/world", ManifestTreeModel::AreaColumn).data().toString(), QString("12.8"));
        QCOMPARE(node("/world/sky", ManifestTreeModel::TopColumn).data().toString(), QString("16"));
        QCOMPARE(node("/set/hidden", ManifestTreeModel::AreaColumn).data().toString(), QString("0.0"));
        QCOMPARE(node("/set/room/lamp", ManifestTreeModel::IdColumn).data().toString(),
                 QString::fromStdString(id_to_hex(id_from_name("/set/room/lamp"))));
        QVERIFY(!node("/set/room", ManifestTreeModel::IdColumn).data().isValid());  // not a name
        // The node's area is the sum of its matte.
        emit tree()->toggled(*tree()->outline()->tree().find("/set/room"), true);
        QCOMPARE(field(), QString("/set/room/*"));
        QVERIFY(std::abs(window_->model().matte().sum() - 11.2) < 1e-5);
    }

    void rows_sort_by_name_or_by_area() {
        panel()->view()->sortByColumn(ManifestTreeModel::AreaColumn, Qt::DescendingOrder);
        QCOMPARE(row_labels(*tree()), QStringList({"/world", "/set", "chair01"}));
        QCOMPARE(row_labels(*tree(), node("/set")), QStringList({"/room", "/hidden"}));
        panel()->view()->sortByColumn(ManifestTreeModel::AreaColumn, Qt::AscendingOrder);
        QCOMPARE(row_labels(*tree()), QStringList({"chair01", "/set", "/world"}));
        panel()->view()->sortByColumn(ManifestTreeModel::NameColumn, Qt::DescendingOrder);
        QCOMPARE(row_labels(*tree()), QStringList({"chair01", "/world", "/set"}));
    }

    void the_visible_switch_hides_what_the_frame_does_not_show() {
        QVERIFY(!panel()->visible_switch()->isChecked());  // 7 names: off by default
        panel()->view()->expand(node("/set"));
        QTest::mouseClick(panel()->visible_switch(), Qt::LeftButton);
        QVERIFY(tree()->visible_only());
        QCOMPARE(row_labels(*tree(), node("/set")), QStringList({"/room"}));
        QVERIFY(!node("/set/hidden").isValid());
        QVERIFY(panel()->view()->isExpanded(node("/set")));  // what was open stays open
        QTest::mouseClick(panel()->visible_switch(), Qt::LeftButton);
        QCOMPARE(row_labels(*tree(), node("/set")), QStringList({"/hidden", "/room"}));

        // Over 1,000 names it starts on: 1,500 names, two in the frame.
        const QString large = dir_.filePath("large.exr");
        write_large_manifest(large.toStdString());
        auto w = make_window();
        QVERIFY(open_and_wait(*w, large));
        ManifestPanel* p = w->manifest_panel();
        QVERIFY(p->visible_switch()->isChecked());
        const QModelIndex bulk = p->tree()->index(0, 0);
        QCOMPARE(bulk.data().toString(), QString("/bulk"));
        QCOMPARE(row_labels(*p->tree(), bulk), QStringList({"/item_0007", "/item_1234"}));
        QCOMPARE(p->summary_text(), QString("1,500 names, 2 in this frame, no collisions"));
        p->set_visible_only(false);
        QCOMPARE(p->tree()->rowCount(bulk), 1500);
    }

    void checking_a_node_adds_its_subtree_and_ctrl_excludes() {
        QTreeView* view = panel()->view();
        view->expand(node("/set"));
        view->expand(node("/set/room"));
        QTest::mouseClick(view->viewport(), Qt::LeftButton, {}, check_box_pos(view, node("/set/room")));
        QCOMPARE(field(), QString("/set/room/*"));
        QCOMPARE(node("/set/room").data(Qt::CheckStateRole).toInt(), int(Qt::Checked));
        QCOMPARE(node("/set").data(Qt::CheckStateRole).toInt(), int(Qt::PartiallyChecked));
        QVERIFY(std::abs(window_->model().matte().sum() - 11.2) < 1e-5);
        // Ctrl removes: an exclusion, as a Ctrl+click on the canvas.
        QTest::mouseClick(view->viewport(), Qt::LeftButton, Qt::ControlModifier,
                          check_box_pos(view, node("/set/room/chair01")));
        QCOMPARE(field(), QString("/set/room/*, -/set/room/chair01/*"));
        QCOMPARE(node("/set/room").data(Qt::CheckStateRole).toInt(), int(Qt::PartiallyChecked));
        QVERIFY(std::abs(window_->model().matte().sum() - 7.2) < 1e-5);
        // Checking it again lifts the exclusion: the list stays short.
        QTest::mouseClick(view->viewport(), Qt::LeftButton, {}, check_box_pos(view, node("/set/room/chair01")));
        QCOMPARE(field(), QString("/set/room/*"));
        // With the Remove toggle, a check box removes too; unchecking all that was added empties the list.
        window_->remove_action()->setChecked(true);
        QTest::mouseClick(view->viewport(), Qt::LeftButton, {}, check_box_pos(view, node("/set")));
        window_->remove_action()->setChecked(false);
        QCOMPARE(field(), QString());
        // Return (or a double click) on a row adds it.
        view->expand(node("chair01"));
        view->setCurrentIndex(node("chair01:seat"));
        QTest::keyClick(view, Qt::Key_Return);
        QCOMPARE(field(), QString("chair01:seat"));
        // An exclusion outside the node undoes an add: said in the status bar, the list kept.
        window_->matte_list_field()->setText("*, -chair01:*");
        window_->apply_matte_list();
        QTest::mouseClick(view->viewport(), Qt::LeftButton, {}, check_box_pos(view, node("chair01:back")));
        QCOMPARE(field(), QString("*, -chair01:*"));
        QCOMPARE(window_->statusBar()->currentMessage(),
                 QString("cannot add chair01:back: the exclusion -chair01:* still removes part of it; remove that "
                         "exclusion first"));
        QCOMPARE(node("chair01:back").data(Qt::CheckStateRole).toInt(), int(Qt::Unchecked));
    }

    void hovering_a_row_lights_its_pixels() {
        QTreeView* view = panel()->view();
        view->expand(node("/set"));
        QVERIFY(window_->canvas()->overlay().isNull());
        QEvent left(QEvent::Leave);  // the view forgets the row the mouse was last over
        QApplication::sendEvent(view->viewport(), &left);
        QTest::mouseMove(view->viewport(), view->visualRect(node("/set/room")).center());
        QVERIFY(window_->canvas()->overlay().isNull());  // lit once the cursor rests on the row
        QTRY_VERIFY(!window_->canvas()->overlay().isNull());
        const QImage overlay = window_->canvas()->overlay();
        QCOMPARE(overlay.size(), QSize(8, 4));
        // 0.6 of the coverage, in alpha: the legs and the lamp, and the lamp's 0.2 on the right.
        QCOMPARE(qAlpha(overlay.pixel(0, 0)), 153);
        QCOMPARE(qAlpha(overlay.pixel(3, 1)), 153);
        QCOMPARE(qAlpha(overlay.pixel(5, 2)), 31);
        QCOMPARE(qAlpha(overlay.pixel(0, 2)), 0);  // chair01:seat
        QTest::mouseMove(view->viewport(), view->visualRect(node("/world")).center());
        QTRY_COMPARE(qAlpha(window_->canvas()->overlay().pixel(5, 2)), 122);  // 0.6 x 0.8
        QCOMPARE(qAlpha(window_->canvas()->overlay().pixel(0, 0)), 0);
        // Leaving the rows puts the canvas back.
        QEvent leave(QEvent::Leave);
        QApplication::sendEvent(view->viewport(), &leave);
        QVERIFY(window_->canvas()->overlay().isNull());
    }

    void a_pick_reveals_its_name_in_the_tree() {
        // A search that hides the name is cleared; its parents open; its row becomes current.
        panel()->set_filter(QStringLiteral("seat"));
        QCOMPARE(row_labels(*tree()), QStringList({"chair01"}));
        click(*window_->canvas(), 1, 0);
        QCOMPARE(field(), QString("/set/room/chair01/leg1"));
        QVERIFY(panel()->search()->text().isEmpty());
        QTreeView* view = panel()->view();
        QCOMPARE(view->currentIndex(), node("/set/room/chair01/leg1"));
        QVERIFY(view->isExpanded(node("/set")));
        QVERIFY(view->isExpanded(node("/set/room")));
        QVERIFY(view->isExpanded(node("/set/room/chair01")));
        QCOMPARE(node("/set/room/chair01/leg1").data(Qt::CheckStateRole).toInt(), int(Qt::Checked));
        // A Ctrl+click removes it and still shows where it is.
        click(*window_->canvas(), 1, 0, Qt::ControlModifier);
        QCOMPARE(field(), QString());
        QCOMPARE(view->currentIndex(), node("/set/room/chair01/leg1"));
    }

    void search_keeps_the_parents_of_every_match() {
        QTest::keyClicks(panel()->search(), "LEG");
        QCOMPARE(row_labels(*tree()), QStringList({"/set"}));
        QCOMPARE(row_labels(*tree(), node("/set")), QStringList({"/room"}));
        QCOMPARE(row_labels(*tree(), node("/set/room/chair01")), QStringList({"/leg1", "/leg2"}));
        QVERIFY(panel()->view()->isExpanded(node("/set/room/chair01")));  // few matches: opened
        QCOMPARE(panel()->summary_text(), QString("7 names, 6 in this frame, 2 found, no collisions"));
        // A match inside a name's path, not at a level's start; and no match across two names.
        panel()->set_filter(QStringLiteral("m/ch"));
        QCOMPARE(tree()->search_matches(), std::size_t{2});
        panel()->set_filter(QStringLiteral("back/"));
        QCOMPARE(tree()->search_matches(), std::size_t{0});
        QCOMPARE(tree()->rowCount(), 0);
    }

    void separators_change_the_tree_and_are_remembered() {
        QSettings().clear();
        auto w = make_window(true);
        QVERIFY(open_and_wait(*w, path_));
        ManifestPanel* p = w->manifest_panel();
        QCOMPARE(p->separators(), QString("/:"));
        p->separators_field()->setText(QStringLiteral("/"));
        emit p->separators_field()->editingFinished();
        QVERIFY(wait_for_outline(*w));
        QCOMPARE(row_labels(*p->tree()), QStringList({"/set", "/world", "chair01:back", "chair01:seat"}));
        QCOMPARE(QSettings().value("tree_separators").toString(), QString("/"));
        // A separator that would split a UTF-8 character: core's reason, the tree kept.
        w->set_tree_separators(QString::fromUtf8("/\xc3\xa9"));
        QVERIFY(wait_for_outline(*w));
        QCOMPARE(w->statusBar()->currentMessage(),
                 QString::fromUtf8("the tree's separators '/\xc3\xa9' must be ASCII: a byte of a UTF-8 character "
                                   "would split the character"));
        QCOMPARE(row_labels(*p->tree()), QStringList({"/set", "/world", "chair01:back", "chair01:seat"}));
        w->set_tree_separators(QStringLiteral("/"));
        w->close();
        // A new window splits as the last did.
        auto again = make_window(true);
        QCOMPARE(again->manifest_panel()->separators(), QString("/"));
        QVERIFY(open_and_wait(*again, path_));
        QCOMPARE(row_labels(*again->manifest_panel()->tree()),
                 QStringList({"/set", "/world", "chair01:back", "chair01:seat"}));
        QSettings().clear();
    }

    void cleanupTestCase() { window_.reset(); }
};

QTEST_MAIN(TestViewerTree)
#include "test_viewer_tree.moc"
