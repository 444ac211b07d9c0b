// The manifest's tree as a Qt model over a ManifestOutline: virtual, so only the rows a view
// shows are ever made (a node of 100,000 children costs an array of their indices, not 100,000
// items). Each node shows, for the frame on screen, how many names it holds, its coverage area
// and its top-rank pixels; a check box says whether the selection holds all, some or none of its
// names. Rows can be sorted by name or by a figure, narrowed to what the frame shows, and
// searched (a match keeps its parents). Checking only asks: the window changes the selection
// (select_subtree) and calls refresh_checks().
#pragma once

#include "model/manifest_outline.h"

#include <QAbstractItemModel>

#include <functional>
#include <memory>
#include <optional>
#include <unordered_map>
#include <vector>

namespace cryptomatte::viewer {

class ManifestTreeModel : public QAbstractItemModel {
    Q_OBJECT

public:
    enum Column { NameColumn, NamesColumn, AreaColumn, TopColumn, IdColumn, ColumnCount };

    explicit ManifestTreeModel(QObject* parent = nullptr);

    // A new tree: the figures are dropped until the frame's arrive.
    void set_outline(std::shared_ptr<const ManifestOutline> outline);
    const ManifestOutline* outline() const noexcept { return outline_.get(); }
    // The frame's figures; ignored unless they are of the outline shown.
    void set_figures(std::shared_ptr<const OutlineFigures> figures);
    const OutlineFigures* figures() const noexcept { return figures_.get(); }
    // Only the nodes some pixel of the frame holds (none while the figures are not in).
    void set_visible_only(bool on);
    bool visible_only() const noexcept { return visible_only_; }
    // ManifestOutline::search; returns the names found.
    std::size_t set_search(const std::string& text);
    const std::string& search() const noexcept { return search_; }
    std::size_t search_matches() const noexcept { return matches_; }

    // The selection the check boxes show (the host's, which outlives the model).
    void set_selection(const IdSet* selection) { selection_ = selection; }
    // Counts again the selected names of every node, after the selection changed: through the
    // selected IDs' names when they are few, so a click costs the selection, not the manifest.
    void refresh_checks();
    // Per node: the names of its subtree the selection holds.
    std::size_t selected_names(TreeIndex node) const { return node < selected_.size() ? selected_[node] : 0; }

    // The node of an index, and the index of a node (invalid while a filter hides it).
    static TreeIndex node_of(const QModelIndex& index) noexcept;
    QModelIndex index_of(TreeIndex node, int column = NameColumn) const;

    QModelIndex index(int row, int column, const QModelIndex& parent = {}) const override;
    QModelIndex parent(const QModelIndex& child) const override;
    int rowCount(const QModelIndex& parent = {}) const override;
    int columnCount(const QModelIndex& parent = {}) const override;
    bool hasChildren(const QModelIndex& parent = {}) const override;
    QVariant data(const QModelIndex& index, int role) const override;
    QVariant headerData(int section, Qt::Orientation orientation, int role) const override;
    Qt::ItemFlags flags(const QModelIndex& index) const override;
    bool setData(const QModelIndex& index, const QVariant& value, int role) override;
    void sort(int column, Qt::SortOrder order = Qt::AscendingOrder) override;

signals:
    void toggled(TreeIndex node, bool selected);

private:
    bool shown(TreeIndex node) const;
    // The children of `node` that the filters keep, in the sort order; made when first asked.
    const std::vector<TreeIndex>& rows_of(TreeIndex node) const;
    // Filters or order change: the rows are made again, and the view keeps what is expanded,
    // current and selected wherever those rows are still shown.
    void relayout(const std::function<void()>& change);
    // Repaints every row without changing any (QTreeView repaints its whole viewport for a
    // range).
    void repaint_rows();
    const IdFigures* figures_of(TreeIndex node) const;

    std::shared_ptr<const ManifestOutline> outline_;
    std::shared_ptr<const OutlineFigures> figures_;
    bool visible_only_ = false;
    std::string search_;
    std::vector<std::uint8_t> keep_;  // the search's nodes; empty: every node
    std::size_t matches_ = 0;
    int sort_column_ = NameColumn;
    Qt::SortOrder sort_order_ = Qt::AscendingOrder;
    const IdSet* selection_ = nullptr;
    std::vector<std::uint32_t> selected_;
    mutable std::unordered_map<TreeIndex, std::vector<TreeIndex>> rows_;
    mutable std::vector<std::uint32_t> row_of_;  // a node's row under its parent, once that is made
};

}  // namespace cryptomatte::viewer
