// The manifest as a tree by namespace (names split at '/' and ':', or the separators set in
// the panel), with a search field, a switch that keeps only what the frame shows, and the
// collisions listed above the tree. A node's check box (or a double click) asks to add its
// subtree, or to remove it: unchecking, or with Ctrl, as a Ctrl+click on the canvas removes. The
// window changes the selection.
// Hovering a row reports its node, so the window can light its pixels on the canvas.
#pragma once

#include "app/manifest_tree_model.h"

#include <QWidget>

#include <memory>
#include <string>

class QCheckBox;
class QLabel;
class QLineEdit;
class QTreeView;

namespace cryptomatte::viewer {

class ManifestPanel : public QWidget {
    Q_OBJECT

public:
    // The visible switch starts on for manifests of more names than this.
    static constexpr std::size_t kVisibleOnlyAbove = 1000;
    // A search that finds at most this many names opens the tree to show them all.
    static constexpr std::size_t kExpandMatchesUpTo = 200;

    explicit ManifestPanel(QWidget* parent = nullptr);

    // A new tree (null: none). The visible switch takes its default for the manifest's size
    // unless it was set by hand.
    void set_outline(std::shared_ptr<const ManifestOutline> outline);
    void set_figures(std::shared_ptr<const OutlineFigures> figures);
    void set_selection(const IdSet* selection);
    void refresh_checks();
    // The search: names holding the text, ASCII letters in either case; matches keep their parents.
    void set_filter(const QString& text);
    void set_visible_only(bool on);
    // The separators the tree splits at, as the field shows them.
    QString separators() const;
    void set_separators(const QString& separators);
    // Shows the node of `name`: clears a search that hides it, opens its parents, scrolls to it
    // and makes it current. False when the tree has no such name.
    bool reveal(const std::string& name);

    QLineEdit* search() const noexcept { return search_; }
    QLineEdit* separators_field() const noexcept { return separators_; }
    QCheckBox* visible_switch() const noexcept { return visible_; }
    QTreeView* view() const noexcept { return view_; }
    ManifestTreeModel* tree() const noexcept { return model_; }
    QString summary_text() const;

signals:
    void node_toggled(TreeIndex node, bool selected);
    // The node under the cursor; 0 when the cursor left the rows.
    void node_hovered(TreeIndex node);
    void separators_changed(const QString& separators);

protected:
    bool eventFilter(QObject* watched, QEvent* event) override;
    void resizeEvent(QResizeEvent* event) override;

private:
    void refresh_summary();
    // The modifiers of the click or key that toggled a box: Ctrl makes it a removal.
    Qt::KeyboardModifiers modifiers_;
    void expand_small_search();

    ManifestTreeModel* model_;
    QLineEdit* search_;
    QLineEdit* separators_;
    QCheckBox* visible_;
    bool visible_set_by_hand_ = false;
    QLabel* summary_;
    QTreeView* view_;
};

}  // namespace cryptomatte::viewer
