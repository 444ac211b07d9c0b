#include "app/manifest_panel.h"

#include "app/text_fit.h"

#include <QBrush>
#include <QColor>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QSortFilterProxyModel>
#include <QTreeView>
#include <QVBoxLayout>

#include <unordered_map>

namespace cryptomatte::viewer {

ManifestListModel::ManifestListModel(QObject* parent) : QAbstractTableModel(parent) {}

void ManifestListModel::set_manifest(const Manifest* manifest) {
    beginResetModel();
    rows_.clear();
    collisions_.clear();
    if (manifest) {
        collisions_ = manifest->collisions();
        std::unordered_map<Id, const Collision*> collided;
        for (const Collision& c : collisions_) collided.emplace(c.id, &c);
        rows_.reserve(manifest->size());
        for (const ManifestEntry& e : manifest->entries()) {
            Row row{
                QString::fromStdString(e.name), e.id, QString::fromStdString(id_to_hex(e.id)), {}};
            if (const auto it = collided.find(e.id); it != collided.end())
                for (const std::string& other : it->second->names)
                    if (other != e.name)
                        row.shares +=
                            (row.shares.isEmpty() ? "" : ", ") + QString::fromStdString(other);
            rows_.push_back(std::move(row));
        }
    }
    endResetModel();
}

void ManifestListModel::refresh_checks() {
    if (!rows_.empty())
        emit dataChanged(index(0, NameColumn),
                         index(static_cast<int>(rows_.size()) - 1, NameColumn),
                         {Qt::CheckStateRole});
}

int ManifestListModel::rowCount(const QModelIndex& parent) const {
    return parent.isValid() ? 0 : static_cast<int>(rows_.size());
}

int ManifestListModel::columnCount(const QModelIndex& parent) const {
    return parent.isValid() ? 0 : ColumnCount;
}

QVariant ManifestListModel::data(const QModelIndex& index, int role) const {
    if (!index.isValid() || index.row() >= static_cast<int>(rows_.size())) return {};
    const Row& row = rows_[static_cast<std::size_t>(index.row())];
    const bool collides = !row.shares.isEmpty();
    switch (role) {
        case Qt::DisplayRole:
            if (index.column() == IdColumn) return row.hex;
            return collides ? row.name + QStringLiteral("  (collision)") : row.name;
        case Qt::EditRole: return index.column() == IdColumn ? row.hex : row.name;
        case Qt::CheckStateRole:
            if (index.column() != NameColumn) return {};
            return is_selected_ && is_selected_(row.id) ? Qt::Checked : Qt::Unchecked;
        case Qt::ToolTipRole:
            // The whole name, unless it would run off the screen: then both of its ends.
            if (collides)
                return QStringLiteral("%1 shares ID %2 with %3: their mattes cannot be told apart")
                    .arg(elide_middle(row.name, kTooltipChars), row.hex, elide_middle(row.shares, kTooltipChars));
            return QStringLiteral("%1  %2").arg(row.hex, elide_middle(row.name, kTooltipChars));
        case Qt::ForegroundRole:
            if (collides) return QBrush(QColor(230, 140, 40));
            return {};
        default: return {};
    }
}

QVariant ManifestListModel::headerData(int section, Qt::Orientation orientation, int role) const {
    if (orientation != Qt::Horizontal || role != Qt::DisplayRole) return {};
    return section == NameColumn ? QStringLiteral("Name") : QStringLiteral("ID");
}

Qt::ItemFlags ManifestListModel::flags(const QModelIndex& index) const {
    if (!index.isValid()) return Qt::NoItemFlags;
    Qt::ItemFlags f = Qt::ItemIsEnabled | Qt::ItemIsSelectable;
    if (index.column() == NameColumn) f |= Qt::ItemIsUserCheckable;
    return f;
}

bool ManifestListModel::setData(const QModelIndex& index, const QVariant& value, int role) {
    if (role != Qt::CheckStateRole || !index.isValid() || index.column() != NameColumn)
        return false;
    const Row& row = rows_[static_cast<std::size_t>(index.row())];
    emit toggled(row.name, value.toInt() == Qt::Checked);
    return true;
}

ManifestPanel::ManifestPanel(QWidget* parent) : QWidget(parent) {
    model_ = new ManifestListModel(this);
    proxy_ = new QSortFilterProxyModel(this);
    proxy_->setSourceModel(model_);
    proxy_->setFilterKeyColumn(ManifestListModel::NameColumn);
    proxy_->setFilterRole(Qt::EditRole);
    proxy_->setFilterCaseSensitivity(Qt::CaseInsensitive);

    search_ = new QLineEdit(this);
    search_->setPlaceholderText(tr("Search names"));
    search_->setClearButtonEnabled(true);
    summary_ = new QLabel(this);
    summary_->setWordWrap(true);
    view_ = new QTreeView(this);
    view_->setModel(proxy_);
    view_->setRootIsDecorated(false);
    view_->setUniformRowHeights(true);  // fast with a hundred thousand names
    // Long names differ at their ends (build://project/SHOT/.../leaf_012): keep both ends.
    view_->setTextElideMode(Qt::ElideMiddle);
    view_->setAlternatingRowColors(true);
    view_->header()->setStretchLastSection(false);
    view_->header()->setSectionResizeMode(ManifestListModel::NameColumn, QHeaderView::Stretch);
    view_->header()->setSectionResizeMode(ManifestListModel::IdColumn,
                                          QHeaderView::ResizeToContents);

    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(4, 4, 4, 4);
    layout->addWidget(search_);
    layout->addWidget(summary_);
    layout->addWidget(view_);

    connect(search_, &QLineEdit::textChanged, this, &ManifestPanel::set_filter);
    connect(model_, &ManifestListModel::toggled, this, &ManifestPanel::name_toggled);
}

void ManifestPanel::set_manifest(const Manifest* manifest) {
    model_->set_manifest(manifest);
    summary_->setText(collisions_text());
}

void ManifestPanel::set_is_selected(ManifestListModel::IsSelected is_selected) {
    model_->set_is_selected(std::move(is_selected));
}

void ManifestPanel::refresh_checks() { model_->refresh_checks(); }

void ManifestPanel::set_filter(const QString& text) {
    if (search_->text() != text) search_->setText(text);
    proxy_->setFilterFixedString(text);
}

QString ManifestPanel::collisions_text() const {
    const int names = model_->rowCount();
    const auto& collisions = model_->collisions();
    QString text = names == 1 ? tr("1 name") : tr("%1 names").arg(names);
    if (collisions.empty()) return text + tr(", no collisions");
    text += collisions.size() == 1 ? tr(", 1 collision:")
                                   : tr(", %1 collisions:").arg(collisions.size());
    constexpr std::size_t kListed = 5;
    for (std::size_t i = 0; i < collisions.size() && i < kListed; ++i) {
        QStringList names_of;
        for (const std::string& n : collisions[i].names) names_of << QString::fromStdString(n);
        text += QStringLiteral("\n%1 share %2")
                    .arg(names_of.join(QStringLiteral(", ")),
                         QString::fromStdString(id_to_hex(collisions[i].id)));
    }
    if (collisions.size() > kListed)
        text += tr("\n... and %1 more").arg(collisions.size() - kListed);
    return text;
}

}  // namespace cryptomatte::viewer
