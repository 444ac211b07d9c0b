#include "app/manifest_panel.h"

#include <QCheckBox>
#include <QEvent>
#include <QInputEvent>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QLocale>
#include <QTreeView>
#include <QVBoxLayout>

namespace cryptomatte::viewer {

ManifestPanel::ManifestPanel(QWidget* parent) : QWidget(parent) {
    model_ = new ManifestTreeModel(this);

    search_ = new QLineEdit(this);
    search_->setPlaceholderText(tr("Search names"));
    search_->setClearButtonEnabled(true);
    separators_ = new QLineEdit(QStringLiteral("/:"), this);
    separators_->setToolTip(tr("The characters names are split at into the tree (none: a flat list)"));
    separators_->setMaximumWidth(separators_->fontMetrics().horizontalAdvance(QLatin1Char('0')) * 8);
    auto* split_label = new QLabel(tr("Split at"), this);
    split_label->setBuddy(separators_);
    visible_ = new QCheckBox(tr("Only in this frame"), this);
    visible_->setToolTip(tr("Hide the names no pixel of the frame holds"));
    summary_ = new QLabel(this);
    summary_->setWordWrap(true);

    view_ = new QTreeView(this);
    view_->setModel(model_);
    view_->setUniformRowHeights(true);  // rows are laid out by count, never measured one by one
    // Long names differ at their ends (build://project/SHOT/.../leaf_012): keep both ends.
    view_->setTextElideMode(Qt::ElideMiddle);
    view_->setAlternatingRowColors(true);
    view_->setSortingEnabled(true);
    view_->sortByColumn(ManifestTreeModel::NameColumn, Qt::AscendingOrder);
    view_->setMouseTracking(true);
    view_->viewport()->installEventFilter(this);
    view_->header()->setStretchLastSection(false);
    view_->header()->setSectionResizeMode(ManifestTreeModel::NameColumn, QHeaderView::Stretch);
    for (int c = ManifestTreeModel::NamesColumn; c < ManifestTreeModel::ColumnCount; ++c)
        view_->header()->setSectionResizeMode(c, QHeaderView::Interactive);
    // The names get the room: the figures are narrow, and the ID (in every row's tooltip) is
    // hidden until the panel is wide enough for it.
    const int digit = view_->fontMetrics().horizontalAdvance(QLatin1Char('0'));
    view_->header()->resizeSection(ManifestTreeModel::NamesColumn, digit * 7);
    view_->header()->resizeSection(ManifestTreeModel::AreaColumn, digit * 9);
    view_->header()->resizeSection(ManifestTreeModel::TopColumn, digit * 8);
    view_->header()->resizeSection(ManifestTreeModel::IdColumn, digit * 10);
    view_->setColumnHidden(ManifestTreeModel::IdColumn, true);

    auto* options = new QHBoxLayout;
    options->addWidget(visible_);
    options->addStretch();
    options->addWidget(split_label);
    options->addWidget(separators_);
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(4, 4, 4, 4);
    layout->addWidget(search_);
    layout->addLayout(options);
    layout->addWidget(summary_);
    layout->addWidget(view_);

    connect(search_, &QLineEdit::textChanged, this, &ManifestPanel::set_filter);
    connect(visible_, &QCheckBox::clicked, this, [this](bool on) {
        visible_set_by_hand_ = true;
        set_visible_only(on);
    });
    connect(separators_, &QLineEdit::editingFinished, this, [this] { emit separators_changed(separators_->text()); });
    view_->installEventFilter(this);
    connect(model_, &ManifestTreeModel::toggled, this, [this](TreeIndex node, bool selected) {
        emit node_toggled(node, selected && !(modifiers_ & Qt::ControlModifier));
    });
    // A double click (or Return) on a row adds its subtree, as checking it does.
    connect(view_, &QTreeView::activated, this, [this](const QModelIndex& index) {
        if (index.isValid()) emit node_toggled(ManifestTreeModel::node_of(index), !(modifiers_ & Qt::ControlModifier));
    });
    connect(view_, &QTreeView::entered, this,
            [this](const QModelIndex& index) { emit node_hovered(ManifestTreeModel::node_of(index)); });
}

void ManifestPanel::set_outline(std::shared_ptr<const ManifestOutline> outline) {
    if (outline && !visible_set_by_hand_) {
        const bool on = outline->manifest()->size() > kVisibleOnlyAbove;
        visible_->setChecked(on);
        model_->set_visible_only(on);
    }
    model_->set_outline(std::move(outline));
    // A tree under one namespace (everything in /obj) opens down to where it branches.
    QModelIndex only;
    for (int depth = 0; depth < 16 && model_->rowCount(only) == 1; ++depth) {
        only = model_->index(0, 0, only);
        view_->expand(only);
    }
    expand_small_search();
    refresh_summary();
}

void ManifestPanel::set_figures(std::shared_ptr<const OutlineFigures> figures) {
    model_->set_figures(std::move(figures));
    refresh_summary();
}

void ManifestPanel::set_selection(const IdSet* selection) { model_->set_selection(selection); }

void ManifestPanel::refresh_checks() { model_->refresh_checks(); }

void ManifestPanel::set_filter(const QString& text) {
    if (search_->text() != text) search_->setText(text);
    model_->set_search(text.toStdString());
    expand_small_search();
    refresh_summary();
}

void ManifestPanel::set_visible_only(bool on) {
    if (visible_->isChecked() != on) visible_->setChecked(on);
    model_->set_visible_only(on);
    refresh_summary();
}

QString ManifestPanel::separators() const { return separators_->text(); }

void ManifestPanel::set_separators(const QString& separators) {
    if (separators_->text() != separators) separators_->setText(separators);
}

void ManifestPanel::expand_small_search() {
    if (model_->search().empty() || model_->search_matches() > kExpandMatchesUpTo) return;
    view_->expandAll();  // only the matches and their parents are rows
}

bool ManifestPanel::reveal(const std::string& name) {
    const ManifestOutline* outline = model_->outline();
    if (!outline) return false;
    const auto node = outline->tree().find(name);
    if (!node || !outline->tree().nodes()[*node].is_name) return false;
    QModelIndex index = model_->index_of(*node);
    if (!index.isValid() && !model_->search().empty()) {
        set_filter(QString());
        index = model_->index_of(*node);
    }
    if (!index.isValid()) return false;  // the visible switch hides it: the frame does not show it
    for (QModelIndex up = index.parent(); up.isValid(); up = up.parent()) view_->expand(up);
    view_->setCurrentIndex(index);
    view_->scrollTo(index, QAbstractItemView::PositionAtCenter);
    return true;
}

void ManifestPanel::resizeEvent(QResizeEvent* event) {
    QWidget::resizeEvent(event);
    const int digit = view_->fontMetrics().horizontalAdvance(QLatin1Char('0'));
    view_->setColumnHidden(ManifestTreeModel::IdColumn, width() < digit * 80);
}

bool ManifestPanel::eventFilter(QObject* watched, QEvent* event) {
    if (watched == view_->viewport() && event->type() == QEvent::Leave) emit node_hovered(0);
    switch (event->type()) {
        case QEvent::MouseButtonPress:
        case QEvent::MouseButtonRelease:
        case QEvent::MouseButtonDblClick:
        case QEvent::KeyPress: modifiers_ = static_cast<QInputEvent*>(event)->modifiers(); break;
        default: break;
    }
    return QWidget::eventFilter(watched, event);
}

QString ManifestPanel::summary_text() const { return summary_->text(); }

void ManifestPanel::refresh_summary() {
    const ManifestOutline* outline = model_->outline();
    if (!outline) {
        summary_->setText(QString());
        return;
    }
    const QLocale locale;
    const std::size_t names = outline->manifest()->size();
    QString text = names == 1 ? tr("1 name") : tr("%1 names").arg(locale.toString(static_cast<qulonglong>(names)));
    if (const OutlineFigures* f = model_->figures())
        text += tr(", %1 in this frame").arg(locale.toString(static_cast<qulonglong>(f->visible_names)));
    else if (model_->visible_only())
        text += tr(", finding what this frame shows...");
    if (!model_->search().empty())
        text += model_->search_matches() == 1
                    ? tr(", 1 found")
                    : tr(", %1 found").arg(locale.toString(static_cast<qulonglong>(model_->search_matches())));
    const auto& collisions = outline->collisions();
    if (collisions.empty()) {
        summary_->setText(text + tr(", no collisions"));
        return;
    }
    text += collisions.size() == 1 ? tr(", 1 collision:") : tr(", %1 collisions:").arg(collisions.size());
    constexpr std::size_t kListed = 5;
    for (std::size_t i = 0; i < collisions.size() && i < kListed; ++i) {
        QStringList names_of;
        for (const std::string& n : collisions[i].names) names_of << QString::fromStdString(n);
        text += QStringLiteral("\n%1 share %2")
                    .arg(names_of.join(QStringLiteral(", ")), QString::fromStdString(id_to_hex(collisions[i].id)));
    }
    if (collisions.size() > kListed) text += tr("\n... and %1 more").arg(collisions.size() - kListed);
    summary_->setText(text);
}

}  // namespace cryptomatte::viewer
