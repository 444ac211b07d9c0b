// The viewer's document, with no UI in it: the loaded frame, the chosen Cryptomatte type,
// and a Keyer node whose matte_list parameter is the selection. Everything it shows or
// changes goes through core: mattes and previews from compute_mattes / compute_preview over
// the ranks in memory, picking from Keyer::pick, names from the manifest's ID index.
#pragma once

#include "model/frame_loader.h"
#include "model/pixel_readout.h"

#include <cryptomatte/image.h>
#include <cryptomatte/id.h>
#include <cryptomatte/manifest_tree.h>
#include <cryptomatte/matte_list.h>
#include <cryptomatte/nodes/keyer.h>
#include <cryptomatte/nodes/preview_node.h>

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace cryptomatte::viewer {

class ImageModel {
public:
    ImageModel();

    // ---- Loading: FrameLoader's updates, applied on the UI thread.
    enum class State { Empty, Loading, Ready, Failed };

    // From now on only updates of `request` are applied; the current frame stays on screen
    // until the new one's first update arrives.
    void expect(std::uint64_t request) noexcept { expected_ = request; }
    std::uint64_t expected() const noexcept { return expected_; }
    // False (and nothing changes) for an update of another request.
    bool apply(const LoadUpdate& update);
    // A failure found before any load started (a bad sequence pattern): nothing is shown
    // and no update is accepted until the next expect().
    void fail(const std::filesystem::path& path, const std::string& error);

    State state() const noexcept { return state_; }
    const std::string& error() const noexcept { return error_; }
    // Why a frame that loaded holds no ranks (LoadUpdate::notice); empty otherwise.
    const std::string& notice() const noexcept { return notice_; }
    double progress() const noexcept { return progress_; }
    const std::filesystem::path& path() const noexcept { return path_; }
    const CryptomatteFile* file() const noexcept { return file_.get(); }
    // Null until the chosen type's ranks are in memory.
    const Frame* frame() const noexcept { return frame_.get(); }
    const std::shared_ptr<const Frame>& shared_frame() const noexcept { return frame_; }
    // The whole frame (beauty, every type) is in.
    bool complete() const noexcept { return state_ == State::Ready; }
    // Preview colours of the bands decoded so far, while a large file loads.
    const std::vector<FloatImage>& bands() const noexcept { return bands_; }
    bool coarse() const noexcept { return coarse_; }
    Box display_window() const noexcept;
    // The chosen type's data window (from the header, so known while loading).
    Box data_window() const noexcept;
    // The notice, the file's warnings, why each type that cannot be decoded is not offered, the chosen
    // type's warnings, then the selection's.
    std::vector<std::string> warnings() const;
    // Changes whenever frame(), the type or bands() do: for caches.
    unsigned frame_revision() const noexcept { return frame_revision_; }

    // ---- The Cryptomatte type.
    std::vector<std::string> type_names() const;  // the usable types of the file
    const std::string& type() const noexcept { return type_; }
    // False when the frame does not hold `name` (yet); the type is remembered anyway. Each type
    // keeps its own matte list: switching type shows the list last used with that type (empty
    // at first), never the other type's list hashed against this manifest.
    bool set_type(const std::string& name);
    // The chosen type's ranks and manifest, once they are in memory; else null.
    const LoadedType* loaded_type() const noexcept;

    // ---- The selection: the Keyer's matte_list parameter, in the CLI's grammar.
    const Keyer& keyer() const noexcept { return keyer_; }
    const std::string& matte_list() const;
    // Returns the parse error (cryptomatte::Error text) and keeps the old list when `text`
    // does not parse.
    std::optional<std::string> set_matte_list(const std::string& text);
    // The matte list resolved against the current type, per frame (patterns stay patterns).
    const IdSet& selection() const noexcept { return selection_; }
    const Warnings& selection_warnings() const noexcept { return selection_warnings_; }
    // The Nuke picker (Keyer::pick) at display pixel (x, y); the entry added or removed.
    std::optional<MatteEntry> pick(int x, int y, Keyer::PickAction action);
    // A node of the manifest's tree checked (its subtree added) or unchecked (removed; an
    // exclusion where a pattern still selects it), by core's select_subtree. Returns its error
    // (an exclusion outside the node undoes the add) and keeps the list then.
    std::optional<std::string> select_node(const ManifestTree& tree, TreeIndex node, bool selected);
    bool is_selected(Id id) const { return selection_.count(id) != 0; }
    unsigned selection_revision() const noexcept { return selection_revision_; }
    // The gizmo's knob text, normalised, for the clipboard.
    std::string matte_list_for_clipboard() const;
    // A Cryptomatte gizmo on this type with that list, in Nuke's paste format.
    std::string nuke_node_for_clipboard() const;

    // ---- The beauty: one of the frame's colour layers (image.h).
    const std::vector<ColourLayer>& colour_layers() const noexcept { return colour_layers_; }
    // The layer shown as the beauty: the one chosen with set_beauty (kept across the frames that
    // hold it), else find_beauty's; none when the frame has no colour layer that is a beauty.
    const std::optional<ColourLayer>& beauty() const noexcept { return beauty_; }
    // False, and nothing changes, when the frame has no colour layer of that name (label()).
    bool set_beauty(const std::string& label);
    bool has_beauty() const noexcept { return beauty_.has_value(); }
    // Why the beauty is not worth showing first, or "": "no beauty" (no colour layer that is
    // one), or "the beauty (R, G, B) is black" (every pixel 0, as in a render of mattes only).
    const std::string& beauty_problem() const noexcept { return beauty_problem_; }

    // ---- Pixels.
    PixelReadout readout(int x, int y) const;
    // The selection's matte in channel "A" over the display window.
    FloatImage matte() const;
    // The matte of other IDs (a hovered node's), the same way.
    FloatImage matte_of(const IdSet& ids) const;
    // The palette, with the selection highlighted (when there is one) unless `highlight` is off.
    FloatImage preview(PreviewMode mode, bool highlight = true) const;
    // Writes matte() as EXR (float) or PNG/TIFF by extension; throws cryptomatte::Error.
    void export_matte(const std::filesystem::path& path) const;

private:
    void reset_for(const LoadUpdate& update);
    void refresh_selection();
    void refresh_beauty();
    // Keeps the current type's matte list and takes up `type`'s.
    void switch_matte_list(const std::string& type);

    std::uint64_t expected_ = 0;
    State state_ = State::Empty;
    std::string error_;
    std::string notice_;
    double progress_ = 0.0;
    std::filesystem::path path_;
    std::shared_ptr<const CryptomatteFile> file_;
    std::shared_ptr<const Frame> frame_;
    std::vector<FloatImage> bands_;
    bool coarse_ = false;
    std::string type_;
    std::map<std::string, std::string> matte_lists_;  // per type, while another is shown
    std::vector<ColourLayer> colour_layers_;
    std::optional<ColourLayer> beauty_;
    std::string chosen_beauty_;  // the label set_beauty chose, "" for find_beauty's
    std::string beauty_problem_;
    Keyer keyer_;
    IdSet selection_;
    Warnings selection_warnings_;
    unsigned frame_revision_ = 0;
    unsigned selection_revision_ = 0;
};

}  // namespace cryptomatte::viewer
