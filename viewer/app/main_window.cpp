#include "app/main_window.h"

#include "app/frame_slider.h"
#include "app/image_canvas.h"
#include "app/manifest_panel.h"
#include "app/wrapped_text.h"

#include <cryptomatte/nodes/decryptomatte.h>

#include <QAction>
#include <QActionGroup>
#include <QApplication>
#include <QClipboard>
#include <QCloseEvent>
#include <QComboBox>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QDragEnterEvent>
#include <QDropEvent>
#include <QFileDialog>
#include <QFileInfo>
#include <QFontDatabase>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QProgressBar>
#include <QPushButton>
#include <QSettings>
#include <QSlider>
#include <QSpinBox>
#include <QStatusBar>
#include <QTimer>
#include <QToolBar>
#include <QVBoxLayout>

namespace cryptomatte::viewer {

namespace {

constexpr int kMaxRecent = 10;
// Typing applies the matte list after this pause, so a 4K matte is not redone per key.
constexpr int kMatteListDelayMs = 300;
constexpr int kTransientStatusMs = 4000;
constexpr int kReadoutColumns = 48;
// A hovered manifest row lights its pixels after the cursor rests this long.
constexpr int kHoverDelayMs = 40;

QString qstr(const std::string& s) { return QString::fromStdString(s); }

}  // namespace

MainWindow::MainWindow(Options options, QWidget* parent)
    : QMainWindow(parent), options_(std::move(options)),
      transform_(DisplayTransform::create(options_.ocio_configs)) {
    setWindowTitle(QStringLiteral("cryptomatte-viewer"));
    setAcceptDrops(true);

    canvas_ = new ImageCanvas(this);
    setCentralWidget(canvas_);
    canvas_->set_readout([this](int x, int y) { return readout_text(x, y); });
    canvas_->set_message(tr("Open a Cryptomatte EXR: File > Open, or drop it here"));
    connect(canvas_, &ImageCanvas::picked, this, &MainWindow::on_picked);

    build_actions();
    build_menus();
    build_toolbars();
    build_docks();

    progress_ = new QProgressBar(this);
    progress_->setRange(0, 100);
    progress_->setMaximumWidth(160);
    progress_->setVisible(false);
    mode_note_ = new QLabel(this);
    colour_note_ = new QLabel(qstr(transform_.description()), this);
    if (!transform_.notes().empty()) {
        QStringList notes;
        for (const auto& n : transform_.notes()) notes << qstr(n);
        colour_note_->setToolTip(notes.join('\n'));
    }
    statusBar()->addPermanentWidget(mode_note_);
    statusBar()->addPermanentWidget(progress_);
    statusBar()->addPermanentWidget(colour_note_);

    cache_ = std::make_unique<FrameCache>(options_.cache_bytes);
    // The loader calls back on its own thread; the update is handed to this one.
    loader_ = std::make_unique<FrameLoader>([this](LoadUpdate update) {
        auto shared = std::make_shared<LoadUpdate>(std::move(update));
        QMetaObject::invokeMethod(
            this, [this, shared] { on_update(*shared); }, Qt::QueuedConnection);
    });

    outline_builder_ = std::make_unique<OutlineBuilder>([this](OutlineUpdate update) {
        auto shared = std::make_shared<OutlineUpdate>(std::move(update));
        QMetaObject::invokeMethod(
            this, [this, shared] { on_outline(*shared); }, Qt::QueuedConnection);
    });

    rebuild_recent_menu();
    if (options_.use_settings) restore_settings();
    refresh_display_menu();
    mode_actions_.at(mode_)->setChecked(true);
}

MainWindow::~MainWindow() {
    loader_.reset();
    outline_builder_.reset();
}

void MainWindow::build_actions() {
    open_action_ = new QAction(tr("&Open..."), this);
    open_action_->setShortcut(QKeySequence::Open);
    connect(open_action_, &QAction::triggered, this, &MainWindow::open_dialog);

    export_action_ = new QAction(tr("&Export Matte..."), this);
    export_action_->setShortcut(QKeySequence(tr("Ctrl+E")));
    connect(export_action_, &QAction::triggered, this, &MainWindow::export_dialog);

    quit_action_ = new QAction(tr("&Quit"), this);
    quit_action_->setShortcut(QKeySequence::Quit);
    connect(quit_action_, &QAction::triggered, this, &QWidget::close);

    copy_action_ = new QAction(tr("&Copy Matte List"), this);
    copy_action_->setShortcut(QKeySequence(tr("Ctrl+Shift+C")));
    copy_action_->setToolTip(tr("Copy the matte list, ready to paste into the Nuke gizmo"));
    connect(copy_action_, &QAction::triggered, this, &MainWindow::copy_matte_list);

    copy_node_action_ = new QAction(tr("Copy as &Nuke Node"), this);
    copy_node_action_->setShortcut(QKeySequence(tr("Ctrl+Alt+C")));
    copy_node_action_->setToolTip(
        tr("Copy a Cryptomatte gizmo with this layer and matte list: paste it into Nuke's node graph"));
    connect(copy_node_action_, &QAction::triggered, this, &MainWindow::copy_nuke_node);

    clear_action_ = new QAction(tr("C&lear Selection"), this);
    clear_action_->setShortcut(QKeySequence(tr("Ctrl+Shift+X")));
    connect(clear_action_, &QAction::triggered, this, [this] {
        matte_list_->setText(QString());
        apply_matte_list();
    });

    remove_action_ = new QAction(tr("&Remove"), this);
    remove_action_->setCheckable(true);
    remove_action_->setShortcut(QKeySequence(tr("R")));
    remove_action_->setToolTip(tr("Clicks remove from the selection (as Ctrl+click does)"));

    fit_action_ = new QAction(tr("&Fit"), this);
    fit_action_->setShortcut(QKeySequence(tr("F")));
    connect(fit_action_, &QAction::triggered, this, [this] { canvas_->fit(); });
    actual_action_ = new QAction(tr("&1:1"), this);
    actual_action_->setShortcut(QKeySequence(tr("1")));
    connect(actual_action_, &QAction::triggered, this, [this] { canvas_->actual_size(); });
    zoom_in_action_ = new QAction(tr("Zoom &In"), this);
    zoom_in_action_->setShortcuts(
        {QKeySequence(tr("+")), QKeySequence(tr("=")), QKeySequence::ZoomIn});
    connect(zoom_in_action_, &QAction::triggered, this, [this] { canvas_->zoom_in(); });
    zoom_out_action_ = new QAction(tr("Zoom &Out"), this);
    zoom_out_action_->setShortcuts({QKeySequence(tr("-")), QKeySequence::ZoomOut});
    connect(zoom_out_action_, &QAction::triggered, this, [this] { canvas_->zoom_out(); });

    brighter_action_ = new QAction(tr("Exposure +0.5"), this);
    brighter_action_->setShortcut(QKeySequence(tr("]")));
    connect(brighter_action_, &QAction::triggered, this,
            [this] { set_exposure(transform_.exposure() + 0.5); });
    darker_action_ = new QAction(tr("Exposure -0.5"), this);
    darker_action_->setShortcut(QKeySequence(tr("[")));
    connect(darker_action_, &QAction::triggered, this,
            [this] { set_exposure(transform_.exposure() - 0.5); });
    reset_exposure_action_ = new QAction(tr("Reset Exposure"), this);
    reset_exposure_action_->setShortcut(QKeySequence(tr("0")));
    connect(reset_exposure_action_, &QAction::triggered, this, [this] { set_exposure(0.0); });

    next_frame_action_ = new QAction(tr("&Next Frame"), this);
    next_frame_action_->setShortcut(QKeySequence(Qt::Key_Right));
    connect(next_frame_action_, &QAction::triggered, this,
            [this] { show_frame(frame_index_ + 1); });
    previous_frame_action_ = new QAction(tr("&Previous Frame"), this);
    previous_frame_action_->setShortcut(QKeySequence(Qt::Key_Left));
    connect(previous_frame_action_, &QAction::triggered, this,
            [this] { show_frame(frame_index_ - 1); });

    play_action_ = new QAction(tr("&Play"), this);
    play_action_->setCheckable(true);
    play_action_->setShortcut(QKeySequence(Qt::Key_Space));
    play_action_->setToolTip(tr("Play the sequence (Space)"));
    connect(play_action_, &QAction::toggled, this, [this](bool on) { set_playing(on); });
    loop_action_ = new QAction(tr("&Loop"), this);
    loop_action_->setCheckable(true);
    loop_action_->setChecked(true);
    loop_action_->setToolTip(tr("Play the range over and over"));
    connect(loop_action_, &QAction::toggled, this, [this](bool) {
        if (source_.is_sequence()) cache_->look_ahead_from(static_cast<std::size_t>(std::max(0, frame_index_)), loop());
    });
    play_timer_ = new QTimer(this);
    play_timer_->setTimerType(Qt::PreciseTimer);
    connect(play_timer_, &QTimer::timeout, this, &MainWindow::play_tick);
    marks_timer_ = new QTimer(this);
    marks_timer_->setInterval(300);
    connect(marks_timer_, &QTimer::timeout, this, &MainWindow::refresh_frame_marks);

    // One key per mode: B, C, E, M, H, O.
    mode_group_ = new QActionGroup(this);
    const char* keys[] = {"B", "C", "E", "M", "H", "O"};
    static_assert(std::size(keys) == std::size(kViewModes));
    for (std::size_t i = 0; i < std::size(kViewModes); ++i) {
        const ViewMode mode = kViewModes[i];
        auto* action = new QAction(tr(label(mode)), this);
        action->setCheckable(true);
        action->setShortcut(QKeySequence(QString::fromLatin1(keys[i])));
        action->setData(QString::fromLatin1(to_string(mode)));
        mode_group_->addAction(action);
        connect(action, &QAction::triggered, this, [this, mode] { set_mode(mode); });
        mode_actions_[mode] = action;
    }
    // Shortcuts work whatever has focus, except while typing in a text field.
    for (QAction* a : findChildren<QAction*>()) addAction(a);
}

void MainWindow::build_menus() {
    QMenu* file = menuBar()->addMenu(tr("&File"));
    file->addAction(open_action_);
    recent_menu_ = file->addMenu(tr("Open &Recent"));
    file->addSeparator();
    file->addAction(export_action_);
    file->addSeparator();
    file->addAction(quit_action_);

    QMenu* edit = menuBar()->addMenu(tr("&Edit"));
    edit->addAction(copy_action_);
    edit->addAction(copy_node_action_);
    edit->addAction(clear_action_);
    edit->addAction(remove_action_);

    QMenu* view = menuBar()->addMenu(tr("&View"));
    for (ViewMode mode : kViewModes) view->addAction(mode_actions_.at(mode));
    view->addSeparator();
    view->addAction(fit_action_);
    view->addAction(actual_action_);
    view->addAction(zoom_in_action_);
    view->addAction(zoom_out_action_);
    view->addSeparator();
    view->addAction(brighter_action_);
    view->addAction(darker_action_);
    view->addAction(reset_exposure_action_);
    display_menu_ = view->addMenu(tr("&Display"));
    view->addSeparator();
    view->addAction(previous_frame_action_);
    view->addAction(next_frame_action_);
}

void MainWindow::build_toolbars() {
    QToolBar* bar = addToolBar(tr("Main"));
    bar->setObjectName(QStringLiteral("main_toolbar"));
    bar->addAction(open_action_);
    bar->addSeparator();
    for (ViewMode mode : kViewModes) bar->addAction(mode_actions_.at(mode));
    bar->addSeparator();
    bar->addAction(fit_action_);
    bar->addAction(actual_action_);
    bar->addSeparator();
    bar->addAction(remove_action_);
    bar->addSeparator();

    exposure_ = new QDoubleSpinBox(this);
    exposure_->setRange(-16.0, 16.0);
    exposure_->setSingleStep(0.5);
    exposure_->setDecimals(1);
    exposure_->setPrefix(tr("Exposure "));
    exposure_->setSuffix(tr(" EV"));
    connect(exposure_, &QDoubleSpinBox::valueChanged, this, [this](double v) { set_exposure(v); });
    bar->addWidget(exposure_);

    // A chooser in the toolbar, hidden until the file offers more than one choice.
    const auto add_chooser = [&](QComboBox*& box, QAction*& action, const QString& tip, auto choose) {
        box = new QComboBox(this);
        box->setToolTip(tip);
        box->setSizeAdjustPolicy(QComboBox::AdjustToContents);
        connect(box, &QComboBox::activated, this, [this, box, choose](int i) { (this->*choose)(box->itemText(i)); });
        action = bar->addWidget(box);
        action->setVisible(false);
    };
    add_chooser(types_, types_action_, tr("Cryptomatte type"), &MainWindow::set_type);
    add_chooser(beauties_, beauties_action_, tr("The colour layer shown as the beauty"), &MainWindow::set_beauty);

    frame_bar_ = new QToolBar(tr("Frames"), this);
    frame_bar_->setObjectName(QStringLiteral("frame_toolbar"));
    frame_slider_ = new FrameSlider(this);
    frame_slider_->setMinimumWidth(240);
    frame_slider_->setTracking(true);
    frame_label_ = new QLabel(this);
    connect(frame_slider_, &QSlider::valueChanged, this, [this](int v) {
        if (v != frame_index_) show_frame(v);
    });
    fps_ = new QSpinBox(this);
    fps_->setRange(1, 120);
    fps_->setValue(24);
    fps_->setSuffix(tr(" fps"));
    fps_->setToolTip(tr("Playback speed"));
    connect(fps_, &QSpinBox::valueChanged, this, [this](int v) { set_fps(v); });
    frame_bar_->addAction(play_action_);
    frame_bar_->addAction(previous_frame_action_);
    frame_bar_->addWidget(frame_slider_);
    frame_bar_->addAction(next_frame_action_);
    frame_bar_->addWidget(frame_label_);
    frame_bar_->addWidget(fps_);
    frame_bar_->addAction(loop_action_);
    addToolBarBreak();
    addToolBar(Qt::TopToolBarArea, frame_bar_);
    frame_bar_->setVisible(false);
}

void MainWindow::build_docks() {
    // The selection: the matte list in the CLI's grammar, with its errors inline.
    auto* selection = new QWidget(this);
    auto* layout = new QVBoxLayout(selection);
    layout->setContentsMargins(4, 4, 4, 4);
    matte_list_ = new QLineEdit(selection);
    matte_list_->setPlaceholderText(
        tr("matte list, e.g.  hero*, -hero_shadow, \"name, with comma\""));
    matte_list_->setClearButtonEnabled(true);
    matte_list_status_ = new WrappedText(selection);
    auto* buttons = new QHBoxLayout;
    auto* copy = new QPushButton(tr("Copy List"), selection);
    copy->setToolTip(copy_action_->toolTip());
    auto* copy_node = new QPushButton(tr("Copy Nuke Node"), selection);
    copy_node->setToolTip(copy_node_action_->toolTip());
    auto* clear = new QPushButton(tr("Clear"), selection);
    connect(copy, &QPushButton::clicked, copy_action_, &QAction::trigger);
    connect(copy_node, &QPushButton::clicked, copy_node_action_, &QAction::trigger);
    connect(clear, &QPushButton::clicked, clear_action_, &QAction::trigger);
    buttons->addWidget(copy);
    buttons->addWidget(copy_node);
    buttons->addWidget(clear);
    buttons->addStretch();
    layout->addWidget(matte_list_);
    layout->addWidget(matte_list_status_);
    layout->addLayout(buttons);
    layout->addStretch();
    auto* selection_dock = new QDockWidget(tr("Selection"), this);
    selection_dock->setObjectName(QStringLiteral("selection_dock"));
    selection_dock->setWidget(selection);
    addDockWidget(Qt::RightDockWidgetArea, selection_dock);

    matte_list_timer_ = new QTimer(this);
    matte_list_timer_->setSingleShot(true);
    matte_list_timer_->setInterval(kMatteListDelayMs);
    connect(matte_list_timer_, &QTimer::timeout, this, &MainWindow::apply_matte_list);
    connect(matte_list_, &QLineEdit::textEdited, this, &MainWindow::on_matte_list_edited);
    connect(matte_list_, &QLineEdit::returnPressed, this, &MainWindow::apply_matte_list);

    // The pixel under the cursor.
    readout_ = new QLabel(this);
    readout_->setFont(QFontDatabase::systemFont(QFontDatabase::FixedFont));
    readout_->setAlignment(Qt::AlignTop | Qt::AlignLeft);
    readout_->setTextInteractionFlags(Qt::TextSelectableByMouse);
    readout_->setMinimumHeight(readout_->fontMetrics().lineSpacing() * 9);
    // The text never sizes the dock: a hover would widen it and refit the image under the cursor.
    readout_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
    // Wide enough for a rank line with a <float> ID (rank 0  3ae0c3a6  1.0000  <-2.15317856848e+18>);
    // names longer than the panel are cut in the middle (readout_text).
    readout_->setMinimumWidth(readout_->fontMetrics().horizontalAdvance(QLatin1Char('0')) * kReadoutColumns +
                              2 * 4);
    readout_->setMargin(4);
    connect(canvas_, &ImageCanvas::readout_changed, readout_, &QLabel::setText);
    readout_->installEventFilter(this);  // a new width refits the names (eventFilter)
    auto* readout_dock = new QDockWidget(tr("Pixel"), this);
    readout_dock->setObjectName(QStringLiteral("pixel_dock"));
    readout_dock->setWidget(readout_);
    addDockWidget(Qt::RightDockWidgetArea, readout_dock);

    manifest_ = new ManifestPanel(this);
    manifest_->set_selection(&model_.selection());
    hover_timer_ = new QTimer(this);
    hover_timer_->setSingleShot(true);
    hover_timer_->setInterval(kHoverDelayMs);
    connect(hover_timer_, &QTimer::timeout, this, &MainWindow::refresh_hover_overlay);
    connect(manifest_, &ManifestPanel::node_toggled, this, &MainWindow::on_node_toggled);
    connect(manifest_, &ManifestPanel::node_hovered, this, &MainWindow::on_node_hovered);
    connect(manifest_, &ManifestPanel::separators_changed, this, &MainWindow::set_tree_separators);
    auto* manifest_dock = new QDockWidget(tr("Manifest"), this);
    manifest_dock->setObjectName(QStringLiteral("manifest_dock"));
    manifest_dock->setWidget(manifest_);
    addDockWidget(Qt::RightDockWidgetArea, manifest_dock);
}

// ---- Opening.

void MainWindow::open(const QString& text) {
    try {
        source_ = ImageSource::open(text.toStdString());
    } catch (const Error& e) {
        source_ = {};
        loader_->cancel();
        model_.fail(text.toStdString(), e.what());
        refresh_after_frame();
        refresh_display();
        canvas_->set_message(qstr(e.what()));
        show_status(qstr(e.what()));
        frame_bar_->setVisible(false);
        progress_->setVisible(false);
        emit load_finished();
        return;
    }
    add_recent(qstr(source_.text));
    const int frames = static_cast<int>(source_.frames.size());
    frame_bar_->setVisible(source_.is_sequence());
    set_playing(false);
    {
        const QSignalBlocker block(frame_slider_);
        frame_slider_->setRange(0, std::max(0, frames - 1));
    }
    std::vector<std::filesystem::path> paths;
    if (source_.is_sequence())
        for (std::size_t i = 0; i < source_.frames.size(); ++i)
            paths.push_back(source_.is_missing(i) ? std::filesystem::path() : source_.frames[i].path);
    cache_->set_frames(std::move(paths));
    frame_slider_->set_missing(source_.missing);
    frame_slider_->set_cached({});
    if (source_.is_sequence()) marks_timer_->start();
    else marks_timer_->stop();
    frame_index_ = -1;
    first_view_ = true;
    show_frame(static_cast<int>(source_.initial));
}

void MainWindow::show_frame(int index) {
    if (source_.frames.empty()) return;
    index = std::clamp(index, 0, static_cast<int>(source_.frames.size()) - 1);
    if (index == frame_index_) return;
    frame_index_ = index;
    {
        const QSignalBlocker block(frame_slider_);
        frame_slider_->setValue(index);
    }
    const auto& frame = source_.frames[static_cast<std::size_t>(index)];
    frame_label_->setText(frame.frame ? tr("%1 of %2%3")
                                            .arg(*frame.frame)
                                            .arg(qstr(source_.range_text()))
                                            .arg(source_.is_missing(static_cast<std::size_t>(index)) ? tr(", missing") : QString())
                                      : QString());
    setWindowTitle(QStringLiteral("%1 - cryptomatte-viewer")
                       .arg(qstr(source_.label(static_cast<std::size_t>(index)))));
    if (source_.is_sequence()) cache_->look_ahead_from(static_cast<std::size_t>(index), loop());
    if (source_.is_missing(static_cast<std::size_t>(index))) {
        show_missing_frame(frame);
        return;
    }
    if (show_cached_frame(static_cast<std::size_t>(index))) return;

    LoadRequest request;
    request.path = frame.path;
    request.type = model_.type().empty() ? options_.type : model_.type();
    request.progressive = options_.progressive;
    request.scope = options_.scope;
    request.image_channels = options_.image_channels;
    model_.expect(loader_->load(std::move(request)));
    progress_->setValue(0);
    progress_->setVisible(true);
    show_status(tr("Loading %1").arg(qstr(frame.path.string())));
}

bool MainWindow::loading() const {
    return model_.state() == ImageModel::State::Loading || loader_->busy();
}

void MainWindow::on_update(const LoadUpdate& update) {
    if (!model_.apply(update)) return;  // a superseded request
    progress_->setValue(static_cast<int>(100.0 * update.progress()));
    switch (update.kind) {
        case LoadUpdate::Kind::Opened:
            refresh_type_chooser();
            // The tree is split while the ranks decode.
            if (const CryptomatteType* type = update.file ? choose_type(*update.file, update.type) : nullptr)
                request_outline(type->manifest, nullptr);
            if (update.bands_total > 0) canvas_->set_message(QString());
            break;
        case LoadUpdate::Kind::Band:
            refresh_display();
            show_status(tr("Decoding %1: %2 of %3 bands")
                            .arg(qstr(update.type))
                            .arg(update.bands_done)
                            .arg(update.bands_total));
            break;
        case LoadUpdate::Kind::Ranks:
            refresh_after_frame();
            show_status(tr("%1 in memory; reading the beauty").arg(qstr(update.type)));
            break;
        case LoadUpdate::Kind::Complete: {
            progress_->setVisible(false);
            if (source_.is_sequence() && frame_index_ >= 0 && update.frame && update.file)
                cache_->insert(static_cast<std::size_t>(frame_index_),
                               {update.file, update.frame, frame_bytes(*update.frame)});
            refresh_after_frame();
            const auto warnings = model_.warnings();
            show_status(warnings.empty() ? tr("Loaded %1").arg(qstr(update.path.string()))
                                         : tr("Warning: %1").arg(qstr(warnings.front())));
            apply_first_view_rules();
            emit load_finished();
            break;
        }
        case LoadUpdate::Kind::Failed:
            progress_->setVisible(false);
            refresh_after_frame();
            canvas_->set_message(qstr(update.error));
            show_status(qstr(update.error));
            emit load_finished();
            break;
    }
}

QSlider* MainWindow::frame_slider() const noexcept { return frame_slider_; }

// A gap in the sequence is said, on the canvas and in the status bar, never skipped.
void MainWindow::show_missing_frame(const SequenceFrame& frame) {
    loader_->cancel();
    const QString text = tr("frame %1 is missing: %2 is not on disk").arg(*frame.frame).arg(qstr(frame.path.string()));
    model_.fail(frame.path, text.toStdString());
    progress_->setVisible(false);
    refresh_after_frame();
    refresh_display();
    canvas_->set_message(text);
    show_status(text);
    emit load_finished();
}

// A frame decoded ahead goes straight to the model, as a load of it would end.
bool MainWindow::show_cached_frame(std::size_t index) {
    const auto cached = cache_->find(index);
    if (!cached) return false;
    const CryptomatteType* type = choose_type(*cached->file, model_.type());
    if (!type) return false;
    loader_->cancel();
    LoadUpdate opened;
    opened.kind = LoadUpdate::Kind::Opened;
    opened.request = (std::uint64_t(1) << 62) + ++cached_requests_;  // never one of the loader's
    opened.path = source_.frames[index].path;
    opened.file = cached->file;
    opened.type = type->name();
    model_.expect(opened.request);
    on_update(opened);
    LoadUpdate complete = opened;
    complete.kind = LoadUpdate::Kind::Complete;
    complete.frame = cached->frame;
    on_update(complete);
    return true;
}

void MainWindow::refresh_frame_marks() { frame_slider_->set_cached(cache_->cached()); }

void MainWindow::set_playing(bool playing) {
    playing = playing && source_.is_sequence() && source_.frames.size() > 1;
    if (play_action_->isChecked() != playing) {
        const QSignalBlocker block(play_action_);
        play_action_->setChecked(playing);
    }
    if (playing == play_timer_->isActive()) return;
    if (playing) {
        frames_played_ = 0;
        play_timer_->start(1000 / fps());
    } else {
        play_timer_->stop();
    }
}

bool MainWindow::playing() const noexcept { return play_timer_->isActive(); }

void MainWindow::set_fps(int fps) {
    fps = std::clamp(fps, 1, 120);
    if (fps_->value() != fps) {
        const QSignalBlocker block(fps_);
        fps_->setValue(fps);
    }
    if (play_timer_->isActive()) play_timer_->setInterval(1000 / fps);
}

int MainWindow::fps() const noexcept { return fps_->value(); }

void MainWindow::set_loop(bool loop) { loop_action_->setChecked(loop); }

bool MainWindow::loop() const noexcept { return loop_action_->isChecked(); }

// The next frame, once the one shown is complete; at the end, the first again or a stop.
void MainWindow::play_tick() {
    if (loading()) return;
    int next = frame_index_ + 1;
    if (next >= static_cast<int>(source_.frames.size())) {
        if (!loop()) {
            set_playing(false);
            return;
        }
        next = 0;
    }
    ++frames_played_;
    show_frame(next);
}

void MainWindow::refresh_after_frame() {
    refresh_type_chooser();
    refresh_beauty_chooser();
    // A new frame or type: its tree (kept while the names stay) and the frame's figures.
    const LoadedType* type = model_.loaded_type();
    if (type) request_outline(type->manifest, type->ranks);
    else if (model_.state() != ImageModel::State::Loading) request_outline(nullptr, nullptr);
    if (model_.state() != ImageModel::State::Failed) canvas_->set_message(QString());
    canvas_->set_notice(qstr(model_.notice()));
    refresh_selection_views();
}

// A file opens in a mode that shows something: over a beauty that is missing or black, the
// preview colours, saying why (unless --mode asked for the mode).
void MainWindow::apply_first_view_rules() {
    if (!first_view_) return;
    first_view_ = false;
    const bool needs_beauty = mode_ == ViewMode::Beauty || mode_ == ViewMode::Highlight;
    if (!needs_beauty || mode_from_command_line_ || model_.beauty_problem().empty()) return;
    const ViewMode chosen = saved_mode_;
    set_mode(ViewMode::Colors);
    saved_mode_ = chosen;  // a fallback for this file, not the user's choice
    // Only a beauty that exists (black) can be shown on request; never offer one that is missing.
    const QString file = qstr(model_.path().filename().string());
    if (model_.has_beauty())
        show_status(tr("%1: %2, so it opens in %3 (%4 shows the beauty)")
                        .arg(file, qstr(model_.beauty_problem()), tr(label(ViewMode::Colors)),
                             mode_actions_.at(ViewMode::Beauty)->shortcut().toString()));
    else
        show_status(tr("%1: %2, so it opens in %3").arg(file, qstr(model_.beauty_problem()), tr(label(ViewMode::Colors))));
}

void MainWindow::refresh_beauty_chooser() {
    const QSignalBlocker block(beauties_);
    beauties_->clear();
    for (const ColourLayer& l : model_.colour_layers()) beauties_->addItem(qstr(l.label()));
    if (model_.beauty()) beauties_->setCurrentText(qstr(model_.beauty()->label()));
    beauties_action_->setVisible(model_.colour_layers().size() > 1);
}

bool MainWindow::set_beauty(const QString& label) {
    if (!model_.set_beauty(label.toStdString())) return false;
    refresh_beauty_chooser();
    refresh_display();
    return true;
}

void MainWindow::refresh_type_chooser() {
    const auto names = model_.type_names();
    const QSignalBlocker block(types_);
    types_->clear();
    for (const auto& n : names) types_->addItem(qstr(n));
    types_->setCurrentText(qstr(model_.type()));
    // Shown with one type too, so the type keyed is always in view; there is nothing to choose.
    types_action_->setVisible(!names.empty());
    types_->setEnabled(names.size() > 1);
}

QString MainWindow::set_type(const QString& name) {
    const std::string previous = model_.type();
    if (model_.set_type(name.toStdString())) {
        refresh_after_frame();
        return {};
    }
    if (model_.complete()) {
        // The whole frame is in and has no such type: core's error lists the ones it has.
        QString error = tr("no such Cryptomatte type: %1").arg(name);
        try {
            model_.frame()->cryptomatte(name.toStdString());
        } catch (const Error& e) {
            error = qstr(e.what());
        }
        model_.set_type(previous);
        refresh_after_frame();
        show_status(error);
        return error;
    }
    // The frame does not hold it yet (still loading): load again, preferring it.
    if (!source_.frames.empty()) {
        const int index = frame_index_;
        frame_index_ = -1;
        show_frame(index);
    }
    return {};
}

// ---- Display.

void MainWindow::refresh_display() {
    canvas_->set_image(renderer_.render(model_, mode_, transform_));
    const bool fallback = model_.frame() && renderer_.effective_mode() != mode_;
    const QString shown = tr(label(renderer_.effective_mode()));
    QString note;
    if (fallback && !model_.complete()) note = tr("beauty loading: showing %1").arg(shown);
    else if (fallback && !model_.loaded_type()) note = tr("no ranks: showing %1").arg(shown);
    else if (fallback) note = tr("no beauty: showing %1").arg(shown);
    mode_note_->setText(note);
    emit display_updated();
}

void MainWindow::set_mode(ViewMode mode, bool from_command_line) {
    mode_ = mode;
    saved_mode_ = mode;
    mode_from_command_line_ = mode_from_command_line_ || from_command_line;
    mode_actions_.at(mode)->setChecked(true);
    refresh_display();
}

void MainWindow::set_exposure(double stops) {
    if (exposure_->value() != stops) {
        const QSignalBlocker block(exposure_);
        exposure_->setValue(stops);
    }
    transform_.set_exposure(static_cast<float>(stops));
    refresh_display();
}

void MainWindow::refresh_display_menu() {
    display_menu_->clear();
    auto* group = new QActionGroup(display_menu_);
    for (const auto& display : transform_.displays())
        for (const auto& view : transform_.views(display)) {
            QAction* a = display_menu_->addAction(qstr(display + " / " + view));
            a->setCheckable(true);
            a->setChecked(display == transform_.display() && view == transform_.view());
            group->addAction(a);
            connect(a, &QAction::triggered, this, [this, display, view] {
                try {
                    transform_.set_display_view(display, view);
                } catch (const Error& e) {
                    show_status(qstr(e.what()));
                }
                colour_note_->setText(qstr(transform_.description()));
                refresh_display();
            });
        }
}

// ---- Selection.

void MainWindow::on_picked(int x, int y, Qt::KeyboardModifiers modifiers) {
    if (!model_.frame()) {
        show_status(tr("The ranks are still loading"));
        return;
    }
    const bool remove = remove_action_->isChecked() || (modifiers & Qt::ControlModifier);
    const auto entry =
        model_.pick(x, y, remove ? Keyer::PickAction::Remove : Keyer::PickAction::Add);
    if (!entry) {
        show_status(remove ? tr("Nothing selected at (%1, %2) to remove").arg(x).arg(y)
                           : tr("Nothing new to pick at (%1, %2)").arg(x).arg(y));
        return;
    }
    show_status((remove ? tr("Removed %1") : tr("Added %1")).arg(qstr(entry->format())));
    refresh_selection_views();
    if (entry->kind == MatteEntry::Kind::Name) manifest_->reveal(entry->text);
}

void MainWindow::on_matte_list_edited(const QString& text) {
    try {
        MatteList::parse(text.toStdString());
    } catch (const Error& e) {
        matte_list_timer_->stop();
        matte_list_status_->setStyleSheet(QStringLiteral("color: #e05050"));
        matte_list_status_->setText(qstr(e.what()));
        return;
    }
    matte_list_status_->setText(QString());
    matte_list_timer_->start();
}

void MainWindow::apply_matte_list() {
    matte_list_timer_->stop();
    if (const auto error = model_.set_matte_list(matte_list_->text().toStdString())) {
        matte_list_status_->setStyleSheet(QStringLiteral("color: #e05050"));
        matte_list_status_->setText(qstr(*error));
        return;
    }
    refresh_selection_views();
}

// A node checked in the tree: its subtree added, or unchecked (Ctrl, the Remove toggle) removed,
// as a pick does.
void MainWindow::on_node_toggled(TreeIndex node, bool selected) {
    const ManifestOutline* outline = manifest_->tree()->outline();
    if (!outline || !model_.frame()) return;
    if (remove_action_->isChecked()) selected = false;
    if (const auto error = model_.select_node(outline->tree(), node, selected)) {
        show_status(qstr(*error));
        manifest_->refresh_checks();  // the box the click flipped shows the selection again
        return;
    }
    refresh_selection_views();
}

// A hovered row lights its subtree's pixels on the canvas, once the cursor rests on it (a row of
// a million names costs their IDs and a matte; sweeping over rows costs nothing).
void MainWindow::on_node_hovered(TreeIndex node) {
    if (node == hovered_node_) return;
    hovered_node_ = node;
    if (node == 0) {
        hover_timer_->stop();
        canvas_->set_overlay({});
        return;
    }
    hover_timer_->start();
}

void MainWindow::refresh_hover_overlay() {
    const TreeIndex node = hovered_node_;
    const ManifestOutline* outline = manifest_->tree()->outline();
    if (node == 0 || !outline || !model_.frame()) {
        canvas_->set_overlay({});
        return;
    }
    const FloatImage matte = model_.matte_of(outline->tree().subtree_ids(node));
    QImage overlay(matte.window.width(), matte.window.height(), QImage::Format_ARGB32_Premultiplied);
    const float* a = matte.plane(0);
    for (int y = 0; y < matte.window.height(); ++y) {
        auto* row = reinterpret_cast<QRgb*>(overlay.scanLine(y));
        for (int x = 0; x < matte.window.width(); ++x) {
            // A cyan tint, strong enough to find a small object, light enough to see it.
            const float alpha = 0.6f * std::clamp(a[static_cast<std::size_t>(y) * matte.window.width() + x], 0.0f, 1.0f);
            row[x] = qPremultiply(qRgba(60, 220, 255, static_cast<int>(alpha * 255.0f + 0.5f)));
        }
    }
    canvas_->set_overlay(std::move(overlay));
}

void MainWindow::request_outline(std::shared_ptr<const Manifest> manifest, std::shared_ptr<const RankImage> ranks) {
    if (!manifest) {
        outline_manifest_.reset();
        outline_ranks_.reset();
        outline_request_ = outline_builder_->build({});  // what is on its way is stale; the last tree may go
        outline_pending_ = false;
        hovered_node_ = 0;
        canvas_->set_overlay({});
        manifest_->set_outline(nullptr);
        emit outline_updated();
        return;
    }
    if (manifest == outline_manifest_ && ranks == outline_ranks_ && tree_separators_ == outline_separators_) return;
    // Another file's or type's names: the tree on show is not theirs, so it goes until theirs is
    // built, and no click or hover acts on the wrong names meanwhile.
    if (const ManifestOutline* shown = manifest_->tree()->outline(); shown && !same_names(*shown->manifest(), *manifest)) {
        hovered_node_ = 0;
        canvas_->set_overlay({});
        manifest_->set_outline(nullptr);
    }
    outline_manifest_ = manifest;
    outline_ranks_ = ranks;
    outline_separators_ = tree_separators_;
    outline_pending_ = true;
    outline_request_ = outline_builder_->build({std::move(manifest), tree_separators_.toStdString(), std::move(ranks)});
}

void MainWindow::on_outline(const OutlineUpdate& update) {
    if (update.request != outline_request_) return;  // superseded
    if (!update.error.empty()) {
        outline_pending_ = false;
        show_status(qstr(update.error));
        emit outline_updated();
        return;
    }
    if (update.outline.get() != manifest_->tree()->outline()) {
        hovered_node_ = 0;
        canvas_->set_overlay({});
        manifest_->set_outline(update.outline);
    }
    if (update.figures) {
        manifest_->set_figures(update.figures);
        if (hovered_node_ != 0) refresh_hover_overlay();  // the new frame's pixels
    }
    // Done when the figures are in, or when there are no ranks to count them from.
    outline_pending_ = !update.figures && outline_ranks_ != nullptr;
    emit outline_updated();
}

void MainWindow::set_tree_separators(const QString& separators) {
    try {
        check_tree_separators(separators.toStdString());
    } catch (const Error& e) {
        manifest_->set_separators(tree_separators_);
        show_status(qstr(e.what()));
        return;
    }
    manifest_->set_separators(separators);
    if (separators == tree_separators_) return;
    tree_separators_ = separators;
    if (options_.use_settings) QSettings().setValue(QStringLiteral("tree_separators"), separators);
    if (outline_manifest_) request_outline(outline_manifest_, outline_ranks_);
}

void MainWindow::refresh_selection_views() {
    const QString text = qstr(model_.matte_list());
    if (matte_list_->text() != text) matte_list_->setText(text);
    QStringList notes;
    for (const Warning& w : model_.selection_warnings()) notes << qstr(w.message);
    // A selection entry that matches nothing is a warning, as the CLI prints it, not a footnote.
    matte_list_status_->setStyleSheet(notes.isEmpty() ? QStringLiteral("color: palette(mid)")
                                                      : QStringLiteral("color: #e0a030; font-weight: bold"));
    const auto count = model_.selection().size();
    QString summary = count == 1 ? tr("1 ID selected") : tr("%1 IDs selected").arg(count);
    for (const QString& note : notes) summary += "\n" + tr("Warning: %1").arg(note);
    matte_list_status_->setText(model_.frame() ? summary : QString());
    manifest_->refresh_checks();
    refresh_display();
    canvas_->refresh_readout();
}

void MainWindow::copy_matte_list() {
    QApplication::clipboard()->setText(qstr(model_.matte_list_for_clipboard()));
    show_transient_status(tr("Matte list copied"));
}

void MainWindow::copy_nuke_node() {
    QApplication::clipboard()->setText(qstr(model_.nuke_node_for_clipboard()));
    show_transient_status(tr("Nuke node copied: paste it into the node graph"));
}

QString MainWindow::export_matte(const QString& path) {
    try {
        model_.export_matte(path.toStdString());
    } catch (const Error& e) {
        return qstr(e.what());
    }
    show_status(tr("Wrote %1").arg(path));
    return {};
}

QString MainWindow::suggested_export_path() const {
    if (model_.path().empty()) return {};
    const std::filesystem::path& file = model_.path();
    std::string stem = file.stem().string();
    if (!model_.type().empty()) stem.append("_").append(sanitize_channel_name(model_.type()));
    return qstr((file.parent_path() / (stem + ".exr")).string());
}

void MainWindow::export_dialog() {
    const QString path =
        QFileDialog::getSaveFileName(this, tr("Export Matte"), suggested_export_path(),
                                     tr("OpenEXR (*.exr);;PNG (*.png);;TIFF (*.tif)"));
    if (path.isEmpty()) return;
    if (const QString error = export_matte(path); !error.isEmpty())
        QMessageBox::warning(this, tr("Export Matte"), error);
}

// ---- Files, recent files, drag and drop, settings.

void MainWindow::open_dialog() {
    QSettings settings;
    const QString folder = settings.value(QStringLiteral("last_folder")).toString();
    const QString path = QFileDialog::getOpenFileName(this, tr("Open Cryptomatte EXR"), folder,
                                                      tr("OpenEXR (*.exr);;All files (*)"));
    if (path.isEmpty()) return;
    if (options_.use_settings)
        settings.setValue(QStringLiteral("last_folder"), QFileInfo(path).absolutePath());
    open(path);
}

void MainWindow::add_recent(const QString& text) {
    const QString entry = QFileInfo(text).isRelative() ? QFileInfo(text).absoluteFilePath() : text;
    recent_.removeAll(entry);
    recent_.prepend(entry);
    while (recent_.size() > kMaxRecent) recent_.removeLast();
    rebuild_recent_menu();
    if (options_.use_settings) QSettings().setValue(QStringLiteral("recent_files"), recent_);
}

void MainWindow::rebuild_recent_menu() {
    recent_menu_->clear();
    for (const QString& entry : recent_)
        recent_menu_->addAction(entry, this, [this, entry] { open(entry); });
    recent_menu_->setEnabled(!recent_.isEmpty());
}

void MainWindow::dragEnterEvent(QDragEnterEvent* event) {
    for (const QUrl& url : event->mimeData()->urls())
        if (url.isLocalFile()) {
            event->acceptProposedAction();
            return;
        }
}

void MainWindow::dropEvent(QDropEvent* event) {
    for (const QUrl& url : event->mimeData()->urls())
        if (url.isLocalFile()) {
            event->acceptProposedAction();
            open(url.toLocalFile());
            return;
        }
}

void MainWindow::restore_settings() {
    QSettings settings;
    restoreGeometry(settings.value(QStringLiteral("geometry")).toByteArray());
    restoreState(settings.value(QStringLiteral("window_state")).toByteArray());
    if (const auto mode =
            parse_view_mode(settings.value(QStringLiteral("mode")).toString().toStdString()))
        mode_ = saved_mode_ = *mode;
    set_exposure(settings.value(QStringLiteral("exposure"), 0.0).toDouble());
    recent_ = settings.value(QStringLiteral("recent_files")).toStringList();
    rebuild_recent_menu();
    tree_separators_ = settings.value(QStringLiteral("tree_separators"), tree_separators_).toString();
    manifest_->set_separators(tree_separators_);
}

void MainWindow::save_settings() const {
    QSettings settings;
    settings.setValue(QStringLiteral("geometry"), saveGeometry());
    settings.setValue(QStringLiteral("window_state"), saveState());
    settings.setValue(QStringLiteral("mode"), QString::fromLatin1(to_string(saved_mode_)));
    settings.setValue(QStringLiteral("exposure"), static_cast<double>(transform_.exposure()));
    settings.setValue(QStringLiteral("recent_files"), recent_);
}

void MainWindow::closeEvent(QCloseEvent* event) {
    if (options_.use_settings) save_settings();
    event->accept();
}

QString MainWindow::readout_text(int x, int y) const {
    const QFontMetrics metrics(readout_->font());
    const int width = readout_->contentsRect().width() - 2 * readout_->margin();
    const auto fit = [&](const std::string& prefix, const std::string& name) {
        const int room = std::max(width - metrics.horizontalAdvance(qstr(prefix)), metrics.horizontalAdvance(QLatin1Char('0')) * 8);
        return metrics.elidedText(qstr(name), Qt::ElideMiddle, room).toStdString();
    };
    return qstr(model_.readout(x, y).text(fit));
}

bool MainWindow::eventFilter(QObject* watched, QEvent* event) {
    if (watched == readout_ && event->type() == QEvent::Resize) canvas_->refresh_readout();
    return QMainWindow::eventFilter(watched, event);
}

void MainWindow::show_status(const QString& text) { statusBar()->showMessage(text); }

// A confirmation, not a state: it goes after a few seconds, leaving the status bar empty
// rather than stale.
void MainWindow::show_transient_status(const QString& text) { statusBar()->showMessage(text, kTransientStatusMs); }

}  // namespace cryptomatte::viewer
