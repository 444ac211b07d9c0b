// The window only wires things together: menus, toolbars and docks around the canvas, the
// model and the loader. What is shown comes from DisplayRenderer, what a click does from
// ImageModel (Keyer::pick), and the view transform lives in ImageCanvas.
#pragma once

#include "model/display_renderer.h"
#include "model/frame_cache.h"
#include <cryptomatte/display_transform.h>
#include "model/frame_loader.h"
#include "model/image_model.h"
#include "model/image_source.h"
#include "model/outline_builder.h"
#include "model/view_mode.h"

#include <QMainWindow>
#include <QString>
#include <QStringList>

#include <filesystem>
#include <map>
#include <memory>
#include <vector>

class QAction;
class QActionGroup;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QMenu;
class QProgressBar;
class QSlider;
class QSpinBox;
class QTimer;
class QToolBar;

namespace cryptomatte::viewer {

class FrameSlider;
class ImageCanvas;
class ManifestPanel;
class WrappedText;

struct MainWindowOptions {
    // Configs tried after $OCIO; the built-in sRGB curve follows.
    std::vector<std::filesystem::path> ocio_configs;
    // Read and write the window state, mode, exposure and recent files (QSettings).
    bool use_settings = true;
    LoadRequest::Progressive progressive = LoadRequest::Progressive::Auto;
    // What each load reads (LoadRequest): --screenshot reads only what its picture shows.
    LoadRequest::Scope scope = LoadRequest::Scope::Everything;
    bool image_channels = true;
    // The type the first file opens on (--layer), when it has it; choose_type's otherwise.
    std::string type;
    // Bytes of decoded frames a sequence keeps ahead of the frame shown (FrameCache).
    std::size_t cache_bytes = default_cache_budget();
};

class MainWindow : public QMainWindow {
    Q_OBJECT

public:
    using Options = MainWindowOptions;

    explicit MainWindow(Options options = {}, QWidget* parent = nullptr);
    ~MainWindow() override;

    // A file or a sequence pattern (shot.####.exr, shot.%04d.exr); errors show in the window.
    void open(const QString& text);
    void show_frame(int index);  // of a sequence
    int frame_index() const noexcept { return frame_index_; }
    // Playback of a sequence: frames in order at fps(), looping over the range when loop() is
    // on; a frame is shown once the one before is on screen, from the cache when decoded ahead.
    void set_playing(bool playing);
    bool playing() const noexcept;
    void set_fps(int fps);
    int fps() const noexcept;
    void set_loop(bool loop);
    bool loop() const noexcept;
    const FrameCache& frame_cache() const noexcept { return *cache_; }
    // Frames shown since playback last started: for the benchmark's frame rate.
    int frames_played() const noexcept { return frames_played_; }
    const ImageSource& source() const noexcept { return source_; }

    // `from_command_line`: --mode, which the first view keeps even over a black beauty.
    void set_mode(ViewMode mode, bool from_command_line = false);
    ViewMode mode() const noexcept { return mode_; }
    void set_exposure(double stops);
    // Returns the error text (no such type; core's message lists the file's), empty on success.
    QString set_type(const QString& name);
    // A colour layer as the beauty, by its label ("R, G, B", "ViewLayer.Combined", "diffuse").
    bool set_beauty(const QString& label);
    // Applies the matte-list field's text now, as Return does.
    void apply_matte_list();
    // Writes the matte; returns the error text, empty on success.
    QString export_matte(const QString& path);
    void copy_matte_list();
    // A Cryptomatte gizmo keying the type and matte list, in Nuke's paste format (matte_list.h).
    void copy_nuke_node();
    bool loading() const;
    // The manifest's tree or the frame's figures are still being made (OutlineBuilder).
    bool outline_pending() const noexcept { return outline_pending_; }
    // What the tree splits names at; remembered in the settings.
    void set_tree_separators(const QString& separators);

    const ImageModel& model() const noexcept { return model_; }
    const DisplayTransform& display_transform() const noexcept { return transform_; }
    const DisplayRenderer& renderer() const noexcept { return renderer_; }
    ImageCanvas* canvas() const noexcept { return canvas_; }
    QLineEdit* matte_list_field() const noexcept { return matte_list_; }
    WrappedText* matte_list_status() const noexcept { return matte_list_status_; }
    ManifestPanel* manifest_panel() const noexcept { return manifest_; }
    QLabel* readout_label() const noexcept { return readout_; }
    QComboBox* type_chooser() const noexcept { return types_; }
    QComboBox* beauty_chooser() const noexcept { return beauties_; }
    QAction* beauty_chooser_action() const noexcept { return beauties_action_; }
    QLabel* mode_note() const noexcept { return mode_note_; }
    // The name Export Matte suggests: the file's stem and the type, beside the file.
    QString suggested_export_path() const;
    QSlider* frame_slider() const noexcept;
    FrameSlider* frame_marks() const noexcept { return frame_slider_; }
    QLabel* frame_label() const noexcept { return frame_label_; }
    QAction* play_action() const noexcept { return play_action_; }
    QAction* remove_action() const noexcept { return remove_action_; }
    QAction* copy_node_action() const noexcept { return copy_node_action_; }
    QAction* mode_action(ViewMode mode) const { return mode_actions_.at(mode); }
    QAction* type_chooser_action() const noexcept { return types_action_; }
    QToolBar* frame_toolbar() const noexcept { return frame_bar_; }
    QProgressBar* progress_bar() const noexcept { return progress_; }
    QStringList recent_files() const noexcept { return recent_; }

signals:
    // The last update of a load: the whole frame is in, or it failed.
    void load_finished();
    // The canvas got a new or updated image.
    void display_updated();
    // The manifest panel got a new tree or the frame's figures.
    void outline_updated();

protected:
    void closeEvent(QCloseEvent* event) override;
    bool eventFilter(QObject* watched, QEvent* event) override;
    void dragEnterEvent(QDragEnterEvent* event) override;
    void dropEvent(QDropEvent* event) override;

private:
    void build_actions();
    void build_menus();
    void build_toolbars();
    void build_docks();

    void on_update(const LoadUpdate& update);
    void on_picked(int x, int y, Qt::KeyboardModifiers modifiers);
    void on_matte_list_edited(const QString& text);
    void on_node_toggled(TreeIndex node, bool selected);
    void on_node_hovered(TreeIndex node);
    void refresh_hover_overlay();
    void on_outline(const OutlineUpdate& update);
    // Asks for the tree of `manifest` and, with `ranks`, the frame's figures, unless those are
    // what was asked last.
    void request_outline(std::shared_ptr<const Manifest> manifest, std::shared_ptr<const RankImage> ranks);

    void refresh_display();
    void refresh_after_frame();
    void refresh_selection_views();
    void refresh_type_chooser();
    void refresh_beauty_chooser();
    void refresh_frame_marks();
    void show_missing_frame(const SequenceFrame& frame);
    bool show_cached_frame(std::size_t index);
    void play_tick();
    void apply_first_view_rules();
    void refresh_display_menu();
    void show_status(const QString& text);
    void show_transient_status(const QString& text);
    // The Pixel panel's text for (x, y), names cut in the middle to the panel's width.
    QString readout_text(int x, int y) const;

    void open_dialog();
    void export_dialog();
    void add_recent(const QString& text);
    void rebuild_recent_menu();
    void restore_settings();
    void save_settings() const;

    Options options_;
    ImageModel model_;
    DisplayTransform transform_;
    DisplayRenderer renderer_;
    ViewMode mode_ = ViewMode::Highlight;
    ViewMode saved_mode_ = ViewMode::Highlight;  // the last mode chosen, not a first view's fallback
    bool mode_from_command_line_ = false;
    bool first_view_ = false;  // a newly opened file's first complete frame is still to come
    ImageSource source_;
    int frame_index_ = 0;
    QStringList recent_;

    ImageCanvas* canvas_ = nullptr;
    ManifestPanel* manifest_ = nullptr;
    QLineEdit* matte_list_ = nullptr;
    WrappedText* matte_list_status_ = nullptr;
    QTimer* matte_list_timer_ = nullptr;
    QLabel* readout_ = nullptr;
    QComboBox* types_ = nullptr;
    QAction* types_action_ = nullptr;
    QComboBox* beauties_ = nullptr;
    QAction* beauties_action_ = nullptr;
    QDoubleSpinBox* exposure_ = nullptr;
    QToolBar* frame_bar_ = nullptr;
    FrameSlider* frame_slider_ = nullptr;
    QAction* play_action_ = nullptr;
    QAction* loop_action_ = nullptr;
    QSpinBox* fps_ = nullptr;
    QTimer* play_timer_ = nullptr;
    QTimer* marks_timer_ = nullptr;
    int frames_played_ = 0;
    std::uint64_t cached_requests_ = 0;
    QLabel* frame_label_ = nullptr;
    QProgressBar* progress_ = nullptr;
    QLabel* mode_note_ = nullptr;
    QLabel* colour_note_ = nullptr;

    QAction* open_action_ = nullptr;
    QAction* export_action_ = nullptr;
    QAction* copy_action_ = nullptr;
    QAction* copy_node_action_ = nullptr;
    QAction* clear_action_ = nullptr;
    QAction* quit_action_ = nullptr;
    QAction* fit_action_ = nullptr;
    QAction* actual_action_ = nullptr;
    QAction* zoom_in_action_ = nullptr;
    QAction* zoom_out_action_ = nullptr;
    QAction* remove_action_ = nullptr;
    QAction* next_frame_action_ = nullptr;
    QAction* previous_frame_action_ = nullptr;
    QAction* brighter_action_ = nullptr;
    QAction* darker_action_ = nullptr;
    QAction* reset_exposure_action_ = nullptr;
    QActionGroup* mode_group_ = nullptr;
    std::map<ViewMode, QAction*> mode_actions_;
    QMenu* recent_menu_ = nullptr;
    QMenu* display_menu_ = nullptr;

    QString tree_separators_ = QStringLiteral("/:");
    std::uint64_t outline_request_ = 0;
    bool outline_pending_ = false;
    std::shared_ptr<const Manifest> outline_manifest_;  // what was asked last
    std::shared_ptr<const RankImage> outline_ranks_;
    QString outline_separators_;
    TreeIndex hovered_node_ = 0;
    QTimer* hover_timer_ = nullptr;

    // Last, so they are destroyed first: their threads stop before the model goes.
    std::unique_ptr<OutlineBuilder> outline_builder_;
    std::unique_ptr<FrameCache> cache_;
    std::unique_ptr<FrameLoader> loader_;
};

}  // namespace cryptomatte::viewer
