#include "app/manifest_tree_model.h"

#include "app/text_fit.h"

#include <QBrush>
#include <QColor>
#include <QLocale>

#include <algorithm>

namespace cryptomatte::viewer {

namespace {

QString qstr(std::string_view s) { return QString::fromUtf8(s.data(), static_cast<qsizetype>(s.size())); }

}  // namespace

ManifestTreeModel::ManifestTreeModel(QObject* parent) : QAbstractItemModel(parent) {}

void ManifestTreeModel::set_outline(std::shared_ptr<const ManifestOutline> outline) {
    beginResetModel();
    outline_ = std::move(outline);
    figures_.reset();
    rows_.clear();
    row_of_.assign(outline_ ? outline_->tree().nodes().size() : 0, 0);
    keep_ = outline_ && !search_.empty() ? outline_->search(search_, &matches_) : std::vector<std::uint8_t>{};
    if (search_.empty()) matches_ = outline_ ? outline_->manifest()->size() : 0;
    selected_.clear();
    endResetModel();
    refresh_checks();
}

void ManifestTreeModel::set_figures(std::shared_ptr<const OutlineFigures> figures) {
    if (figures && figures->outline != outline_) return;
    // The rows change only when a filter or the order depends on the figures.
    if (visible_only_ || (sort_column_ != NameColumn && sort_column_ != NamesColumn && sort_column_ != IdColumn)) {
        relayout([&] { figures_ = std::move(figures); });
    } else {
        figures_ = std::move(figures);
        repaint_rows();
    }
}

void ManifestTreeModel::set_visible_only(bool on) {
    if (on == visible_only_) return;
    relayout([&] { visible_only_ = on; });
}

std::size_t ManifestTreeModel::set_search(const std::string& text) {
    if (text == search_) return matches_;
    relayout([&] {
        search_ = text;
        if (!outline_) return;
        if (search_.empty()) {
            keep_.clear();
            matches_ = outline_->manifest()->size();
        } else {
            keep_ = outline_->search(search_, &matches_);
        }
    });
    return matches_;
}

void ManifestTreeModel::refresh_checks() {
    if (!outline_) return;
    const ManifestTree& tree = outline_->tree();
    const std::vector<TreeNode>& nodes = tree.nodes();
    selected_.assign(nodes.size(), 0);
    if (selection_ && selection_->size() * 8 < nodes.size()) {
        for (const Id id : *selection_)
            for (const std::string_view name : outline_->manifest()->names_for(id))
                if (const auto at = tree.find(name); at && nodes[*at].is_name)
                    for (TreeIndex n = *at; n != 0; n = nodes[n].parent) ++selected_[n];
    } else if (selection_) {
        for (TreeIndex i = 0; i < nodes.size(); ++i) selected_[i] = nodes[i].is_name && selection_->count(nodes[i].id);
        // Parents come before their children: one backward pass sums the subtrees.
        for (std::size_t i = nodes.size(); i-- > 1;) selected_[nodes[i].parent] += selected_[i];
    }
    repaint_rows();
}

TreeIndex ManifestTreeModel::node_of(const QModelIndex& index) noexcept {
    return index.isValid() ? static_cast<TreeIndex>(index.internalId()) : 0;
}

bool ManifestTreeModel::shown(TreeIndex node) const {
    if (!keep_.empty() && !keep_[node]) return false;
    if (!visible_only_) return true;
    const IdFigures* f = figures_of(node);
    return f && f->pixels > 0;
}

const IdFigures* ManifestTreeModel::figures_of(TreeIndex node) const {
    return figures_ ? &figures_->nodes[node] : nullptr;  // zeros for a node the frame does not show
}

const std::vector<TreeIndex>& ManifestTreeModel::rows_of(TreeIndex node) const {
    if (const auto it = rows_.find(node); it != rows_.end()) return it->second;
    std::vector<TreeIndex>& rows = rows_[node];
    if (!outline_) return rows;
    const std::span<const TreeIndex> children = outline_->tree().children(node);
    rows.reserve(children.size());
    for (const TreeIndex child : children)
        if (shown(child)) rows.push_back(child);
    // The children come in label order; a figure sorts them by that, largest first, ties by label.
    const auto key = [this](TreeIndex n) -> double {
        const IdFigures* f = figures_of(n);
        switch (sort_column_) {
            case NamesColumn: return static_cast<double>(outline_->tree().nodes()[n].names);
            case AreaColumn: return f ? f->area : 0.0;
            case TopColumn: return f ? static_cast<double>(f->top_pixels) : 0.0;
            case IdColumn: return static_cast<double>(outline_->tree().nodes()[n].id);
            default: return 0.0;
        }
    };
    if (sort_column_ != NameColumn) {
        std::vector<std::pair<double, TreeIndex>> keyed;
        keyed.reserve(rows.size());
        for (const TreeIndex n : rows) keyed.emplace_back(key(n), n);
        std::stable_sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
        for (std::size_t i = 0; i < rows.size(); ++i) rows[i] = keyed[i].second;
    }
    if (sort_order_ == (sort_column_ == NameColumn ? Qt::DescendingOrder : Qt::AscendingOrder))
        std::reverse(rows.begin(), rows.end());
    for (std::size_t i = 0; i < rows.size(); ++i) row_of_[rows[i]] = static_cast<std::uint32_t>(i);
    return rows;
}

QModelIndex ManifestTreeModel::index_of(TreeIndex node, int column) const {
    if (!outline_ || node == 0 || node >= outline_->tree().nodes().size()) return {};
    for (TreeIndex at = node; at != 0; at = outline_->tree().nodes()[at].parent)
        if (!shown(at)) return {};
    rows_of(outline_->tree().nodes()[node].parent);
    return createIndex(static_cast<int>(row_of_[node]), column, static_cast<quintptr>(node));
}

void ManifestTreeModel::relayout(const std::function<void()>& change) {
    emit layoutAboutToBeChanged();
    const QModelIndexList before = persistentIndexList();
    std::vector<TreeIndex> nodes;
    nodes.reserve(static_cast<std::size_t>(before.size()));
    for (const QModelIndex& i : before) nodes.push_back(node_of(i));
    change();
    rows_.clear();
    QModelIndexList after;
    after.reserve(before.size());
    for (qsizetype k = 0; k < before.size(); ++k)
        after << index_of(nodes[static_cast<std::size_t>(k)], before[k].column());
    changePersistentIndexList(before, after);
    emit layoutChanged();
}

void ManifestTreeModel::repaint_rows() {
    const int rows = rowCount();
    if (rows > 0) emit dataChanged(index(0, 0), index(rows - 1, ColumnCount - 1));
}

QModelIndex ManifestTreeModel::index(int row, int column, const QModelIndex& parent) const {
    if (!outline_ || row < 0 || column < 0 || column >= ColumnCount) return {};
    if (parent.isValid() && parent.column() != NameColumn) return {};  // only the first column has children
    const std::vector<TreeIndex>& rows = rows_of(node_of(parent));
    if (static_cast<std::size_t>(row) >= rows.size()) return {};
    return createIndex(row, column, static_cast<quintptr>(rows[static_cast<std::size_t>(row)]));
}

QModelIndex ManifestTreeModel::parent(const QModelIndex& child) const {
    if (!outline_ || !child.isValid()) return {};
    const TreeIndex up = outline_->tree().nodes()[node_of(child)].parent;
    if (up == 0) return {};
    rows_of(outline_->tree().nodes()[up].parent);
    return createIndex(static_cast<int>(row_of_[up]), NameColumn, static_cast<quintptr>(up));
}

int ManifestTreeModel::rowCount(const QModelIndex& parent) const {
    if (!outline_ || (parent.isValid() && parent.column() != NameColumn)) return 0;
    return static_cast<int>(rows_of(node_of(parent)).size());
}

int ManifestTreeModel::columnCount(const QModelIndex&) const { return ColumnCount; }

bool ManifestTreeModel::hasChildren(const QModelIndex& parent) const {
    if (!outline_ || (parent.isValid() && parent.column() != NameColumn)) return false;
    const TreeIndex node = node_of(parent);
    // Without a filter, the tree says so without making the rows.
    if (keep_.empty() && !visible_only_) return outline_->tree().nodes()[node].child_count > 0;
    return !rows_of(node).empty();
}

QVariant ManifestTreeModel::data(const QModelIndex& index, int role) const {
    if (!outline_ || !index.isValid()) return {};
    const TreeIndex n = node_of(index);
    const TreeNode& node = outline_->tree().nodes()[n];
    const IdFigures* f = figures_of(n);
    const Collision* collision = node.is_name ? outline_->collision(node.id) : nullptr;
    switch (role) {
        case Qt::DisplayRole:
            switch (index.column()) {
                case NameColumn:
                    return collision ? qstr(node.label()) + QStringLiteral("  (collision)") : qstr(node.label());
                case NamesColumn: return QLocale().toString(static_cast<qulonglong>(node.names));
                case AreaColumn: return f ? QLocale().toString(f->area, 'f', 1) : QVariant();
                case TopColumn: return f ? QLocale().toString(static_cast<qulonglong>(f->top_pixels)) : QVariant();
                case IdColumn: return node.is_name ? QString::fromStdString(id_to_hex(node.id)) : QVariant();
                default: return {};
            }
        case Qt::EditRole: return index.column() == NameColumn ? qstr(node.path) : data(index, Qt::DisplayRole);
        case Qt::CheckStateRole: {
            if (index.column() != NameColumn) return {};
            const std::size_t selected = selected_names(n);
            return selected == 0 ? Qt::Unchecked : selected >= node.names ? Qt::Checked : Qt::PartiallyChecked;
        }
        case Qt::TextAlignmentRole:
            if (index.column() == NameColumn || index.column() == IdColumn) return {};
            return QVariant::fromValue(Qt::AlignRight | Qt::AlignVCenter);
        case Qt::ToolTipRole: {
            // The whole path, unless it would run off the screen: then both of its ends.
            const QString path = elide_middle(qstr(node.path), kTooltipChars);
            if (collision) {
                QStringList others;
                for (const std::string& other : collision->names)
                    if (other != node.path) others << QString::fromStdString(other);
                return QStringLiteral("%1 shares ID %2 with %3: their mattes cannot be told apart")
                    .arg(path, QString::fromStdString(id_to_hex(node.id)),
                         elide_middle(others.join(QStringLiteral(", ")), kTooltipChars));
            }
            QString tip = node.is_name ? QStringLiteral("%1  %2").arg(QString::fromStdString(id_to_hex(node.id)), path)
                                       : path;
            if (node.names > 1 || !node.is_name) tip += QStringLiteral("\n%1 names").arg(node.names);
            if (f)
                tip += QStringLiteral("\n%1 pixels, area %2, top rank in %3")
                           .arg(f->pixels)
                           .arg(f->area, 0, 'f', 2)
                           .arg(f->top_pixels);
            return tip;
        }
        case Qt::ForegroundRole:
            if (collision && index.column() == NameColumn) return QBrush(QColor(230, 140, 40));
            if (f && f->pixels == 0) return QBrush(QColor(128, 128, 128));  // not in this frame
            return {};
        default: return {};
    }
}

QVariant ManifestTreeModel::headerData(int section, Qt::Orientation orientation, int role) const {
    if (orientation != Qt::Horizontal) return {};
    if (role == Qt::ToolTipRole) {
        switch (section) {
            case NamesColumn: return tr("Names in the subtree");
            case AreaColumn: return tr("Coverage area in pixels: the sum of the subtree's mattes in this frame");
            case TopColumn: return tr("Pixels where one of its names is the top rank in this frame");
            default: return {};
        }
    }
    if (role != Qt::DisplayRole) return {};
    switch (section) {
        case NameColumn: return tr("Name");
        case NamesColumn: return tr("Names");
        case AreaColumn: return tr("Area");
        case TopColumn: return tr("Top");
        case IdColumn: return tr("ID");
        default: return {};
    }
}

Qt::ItemFlags ManifestTreeModel::flags(const QModelIndex& index) const {
    if (!index.isValid()) return Qt::NoItemFlags;
    Qt::ItemFlags f = Qt::ItemIsEnabled | Qt::ItemIsSelectable;
    if (index.column() == NameColumn) f |= Qt::ItemIsUserCheckable;
    return f;
}

bool ManifestTreeModel::setData(const QModelIndex& index, const QVariant& value, int role) {
    if (role != Qt::CheckStateRole || !index.isValid() || index.column() != NameColumn) return false;
    emit toggled(node_of(index), value.toInt() == Qt::Checked);
    return true;
}

void ManifestTreeModel::sort(int column, Qt::SortOrder order) {
    if (column < 0 || column >= ColumnCount || (column == sort_column_ && order == sort_order_)) return;
    relayout([&] {
        sort_column_ = column;
        sort_order_ = order;
    });
}

}  // namespace cryptomatte::viewer
