// The manifest as a searchable list with check boxes: a checked name is selected. Names that
// share their ID with another (a collision: their mattes cannot be told apart) are marked,
// and the collisions are listed above the list. Checking only asks: the window changes the
// selection and calls refresh_checks().
#pragma once

#include <cryptomatte/manifest.h>

#include <QAbstractTableModel>
#include <QWidget>

#include <functional>
#include <vector>

class QLabel;
class QLineEdit;
class QSortFilterProxyModel;
class QTreeView;

namespace cryptomatte::viewer {

class ManifestListModel : public QAbstractTableModel {
    Q_OBJECT

public:
    enum Column { NameColumn, IdColumn, ColumnCount };

    using IsSelected = std::function<bool(Id)>;
    explicit ManifestListModel(QObject* parent = nullptr);

    void set_manifest(const Manifest* manifest);
    void set_is_selected(IsSelected is_selected) { is_selected_ = std::move(is_selected); }
    void refresh_checks();

    int rowCount(const QModelIndex& parent = {}) const override;
    int columnCount(const QModelIndex& parent = {}) const override;
    QVariant data(const QModelIndex& index, int role) const override;
    QVariant headerData(int section, Qt::Orientation orientation, int role) const override;
    Qt::ItemFlags flags(const QModelIndex& index) const override;
    bool setData(const QModelIndex& index, const QVariant& value, int role) override;

    const std::vector<Collision>& collisions() const noexcept { return collisions_; }

signals:
    void toggled(const QString& name, bool selected);

private:
    struct Row {
        QString name;
        Id id = 0;
        QString hex;
        QString shares;  // the other names with this ID, on a collision
    };
    std::vector<Row> rows_;
    std::vector<Collision> collisions_;
    IsSelected is_selected_;
};

class ManifestPanel : public QWidget {
    Q_OBJECT

public:
    explicit ManifestPanel(QWidget* parent = nullptr);

    void set_manifest(const Manifest* manifest);
    void set_is_selected(ManifestListModel::IsSelected is_selected);
    void refresh_checks();
    // Case-insensitive substring search over the names.
    void set_filter(const QString& text);

    QLineEdit* search() const noexcept { return search_; }
    QTreeView* view() const noexcept { return view_; }
    ManifestListModel* list() const noexcept { return model_; }
    QSortFilterProxyModel* filtered() const noexcept { return proxy_; }
    QString collisions_text() const;

signals:
    void name_toggled(const QString& name, bool selected);

private:
    ManifestListModel* model_;
    QSortFilterProxyModel* proxy_;
    QLineEdit* search_;
    QLabel* summary_;
    QTreeView* view_;
};

}  // namespace cryptomatte::viewer
