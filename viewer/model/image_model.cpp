#include "model/image_model.h"

#include <cryptomatte/image_io.h>
#include <cryptomatte/matte.h>
#include <cryptomatte/matte_list.h>

#include <algorithm>

namespace cryptomatte::viewer {

ImageModel::ImageModel() {
    // The viewer reads mattes and previews itself; the Keyer never copies the ranks.
    keyer_.parameters().set("remove_channels", true);
    keyer_.parameters().set("preview", std::string("none"));
}

bool ImageModel::apply(const LoadUpdate& update) {
    if (update.request != expected_ || expected_ == 0) return false;
    progress_ = update.progress();
    switch (update.kind) {
        case LoadUpdate::Kind::Opened: reset_for(update); break;
        case LoadUpdate::Kind::Band:
            bands_.push_back(update.preview);
            coarse_ = coarse_ || update.coarse;
            break;
        case LoadUpdate::Kind::Ranks:
            frame_ = update.frame;
            bands_.clear();
            refresh_beauty();
            refresh_selection();
            break;
        case LoadUpdate::Kind::Complete:
            frame_ = update.frame;
            bands_.clear();
            state_ = State::Ready;
            notice_ = update.notice;
            if (!loaded_type() && !frame_->cryptomattes.empty())
                set_type(frame_->cryptomattes.front().name);
            refresh_beauty();
            refresh_selection();
            break;
        case LoadUpdate::Kind::Failed:
            state_ = State::Failed;
            error_ = update.error;
            notice_.clear();
            path_ = update.path;
            file_.reset();
            frame_.reset();
            bands_.clear();
            refresh_beauty();
            refresh_selection();
            break;
    }
    ++frame_revision_;
    return true;
}

void ImageModel::fail(const std::filesystem::path& path, const std::string& error) {
    LoadUpdate failed;
    failed.kind = LoadUpdate::Kind::Failed;
    failed.request = expected_ = std::max<std::uint64_t>(expected_, 1);
    failed.path = path;
    failed.error = error;
    apply(failed);
    expected_ = 0;
}

void ImageModel::reset_for(const LoadUpdate& update) {
    state_ = State::Loading;
    error_.clear();
    notice_.clear();
    path_ = update.path;
    file_ = update.file;
    bands_.clear();
    coarse_ = false;
    // A small file replaces the frame on screen in one go; a large one shows its bands.
    if (update.bands_total > 0) frame_.reset();
    switch_matte_list(update.type);
    type_ = update.type;
    keyer_.parameters().set("layer", type_);
    if (frame_ && !loaded_type()) frame_.reset();
    refresh_selection();
}

Box ImageModel::display_window() const noexcept {
    if (frame_) return frame_->display_window();
    if (file_) {
        for (const CryptomatteType& t : file_->types())
            if (t.name() == type_) return t.display_window;
        if (!file_->types().empty()) return file_->types().front().display_window;
    }
    return {};
}

Box ImageModel::data_window() const noexcept {
    if (const LoadedType* t = loaded_type()) return t->ranks->window();
    if (file_)
        for (const CryptomatteType& t : file_->types())
            if (t.name() == type_) return t.data_window;
    return {};
}

std::vector<std::string> ImageModel::warnings() const {
    std::vector<std::string> out;
    if (!notice_.empty()) out.push_back(notice_);
    if (file_) {
        for (const Warning& w : file_->warnings()) out.push_back(w.text());
        for (const CryptomatteType& t : file_->types()) {
            // Types that cannot be decoded are not offered; say why they are missing (the
            // notice already says it for half ranks).
            if (!t.usable() && !(t.problem_kind == TypeProblem::HalfRanks && !notice_.empty()))
                out.push_back(join_location(file_->path().string(), t.name(), "not shown: " + t.problem));
            if (t.name() == type_)
                for (const Warning& w : t.warnings) out.push_back(w.text());
        }
    }
    for (const Warning& w : selection_warnings_) out.push_back(w.text());
    return out;
}

std::vector<std::string> ImageModel::type_names() const {
    std::vector<std::string> names;
    if (file_)
        for (const CryptomatteType& t : file_->types())
            if (t.usable()) names.push_back(t.name());
    return names;
}

void ImageModel::switch_matte_list(const std::string& type) {
    // A list set before any type (--select) is the first type's.
    if (type == type_ || type_.empty()) return;
    matte_lists_[type_] = matte_list();
    const auto kept = matte_lists_.find(type);
    keyer_.parameters().set("matte_list", kept == matte_lists_.end() ? std::string() : kept->second);
}

bool ImageModel::set_type(const std::string& name) {
    if (name == type_ && loaded_type()) return true;
    switch_matte_list(name);
    type_ = name;
    keyer_.parameters().set("layer", type_);
    refresh_selection();
    ++frame_revision_;
    return loaded_type() != nullptr;
}

const LoadedType* ImageModel::loaded_type() const noexcept {
    if (!frame_) return nullptr;
    for (const LoadedType& t : frame_->cryptomattes)
        if (t.name == type_) return &t;
    return nullptr;
}

const std::string& ImageModel::matte_list() const {
    return keyer_.parameters().get_string("matte_list");
}

std::optional<std::string> ImageModel::set_matte_list(const std::string& text) {
    try {
        MatteList::parse(text);
    } catch (const Error& e) {
        return std::string(e.what());
    }
    if (text == matte_list()) return std::nullopt;
    keyer_.parameters().set("matte_list", text);
    refresh_selection();
    return std::nullopt;
}

void ImageModel::refresh_selection() {
    selection_.clear();
    selection_warnings_.clear();
    if (frame_ && loaded_type()) {
        try {
            selection_ = keyer_.selection(*frame_, &selection_warnings_);
        } catch (const Error& e) {
            selection_warnings_.push_back({{}, type_, e.what()});
        }
    }
    ++selection_revision_;
}

std::optional<MatteEntry> ImageModel::pick(int x, int y, Keyer::PickAction action) {
    if (!frame_ || !loaded_type()) return std::nullopt;
    const std::string before = matte_list();
    auto entry = keyer_.pick(*frame_, x, y, action);
    // Single selection clears the list even when the pick finds only background.
    if (entry || matte_list() != before) refresh_selection();
    return entry;
}

std::optional<std::string> ImageModel::select_node(const ManifestTree& tree, TreeIndex node, bool selected) {
    MatteList list = MatteList::parse(matte_list());
    try {
        select_subtree(list, tree, node, selected);
    } catch (const Error& e) {
        return std::string(e.what());
    }
    keyer_.parameters().set("matte_list", list.format());
    refresh_selection();
    return std::nullopt;
}

std::string ImageModel::matte_list_for_clipboard() const {
    return MatteList::parse(matte_list()).format();
}

std::string ImageModel::nuke_node_for_clipboard() const {
    return nuke_cryptomatte_node(type_, matte_list_for_clipboard());
}

void ImageModel::refresh_beauty() {
    colour_layers_ = frame_ ? cryptomatte::colour_layers(frame_->image.channels) : std::vector<ColourLayer>{};
    beauty_.reset();
    for (const ColourLayer& l : colour_layers_)
        if (!chosen_beauty_.empty() && l.label() == chosen_beauty_) beauty_ = l;
    if (!beauty_) beauty_ = find_beauty(colour_layers_);
    beauty_problem_.clear();
    if (!frame_) return;
    if (!beauty_) {
        beauty_problem_ = "no beauty";
        return;
    }
    const FloatImage& image = frame_->image;
    for (const std::string& channel : beauty_->rgb) {
        const float* plane = image.plane(*image.find_channel(channel));
        if (std::any_of(plane, plane + image.plane_size(), [](float v) { return v != 0.0f; })) return;
    }
    beauty_problem_ = "the beauty (" + beauty_->label() + ") is black";
}

bool ImageModel::set_beauty(const std::string& label) {
    const auto it = std::find_if(colour_layers_.begin(), colour_layers_.end(),
                                 [&](const ColourLayer& l) { return l.label() == label; });
    if (it == colour_layers_.end()) return false;
    chosen_beauty_ = label;
    refresh_beauty();
    ++frame_revision_;
    return true;
}

PixelReadout ImageModel::readout(int x, int y) const {
    PixelReadout r;
    r.x = x;
    r.y = y;
    r.inside_display = display_window().contains(x, y);
    if (!r.inside_display) return r;

    if (frame_) {
        const FloatImage& image = frame_->image;
        // The beauty's channels, as R, G, B (and A).
        if (image.window.contains(x, y) && beauty_) {
            const std::pair<const char*, const std::string*> shown[] = {
                {"R", &beauty_->rgb[0]}, {"G", &beauty_->rgb[1]}, {"B", &beauty_->rgb[2]}, {"A", &beauty_->alpha}};
            for (const auto& [label, channel] : shown)
                if (const auto index = image.find_channel(*channel)) r.channels.emplace_back(label, image.at(x, y, *index));
        }
    }
    const LoadedType* loaded = loaded_type();
    if (!loaded) {
        // Still loading: the data window is known from the header.
        if (file_)
            for (const CryptomatteType& t : file_->types())
                if (t.name() == type_) r.inside_data = t.data_window.contains(x, y);
        return r;
    }
    const RankImage& ranks = *loaded->ranks;
    PickResult picked = cryptomatte::pick(ranks, *loaded->manifest, x, y);
    r.inside_data = picked.inside_data_window;
    r.decoded = true;
    if (!r.inside_data) return r;
    r.ranks = std::move(picked.ranks);
    r.matte = compute_mattes(ranks, {selection_}, {}, {}, Box{x, y, x, y}).at(x, y);
    return r;
}

FloatImage ImageModel::matte() const {
    const LoadedType* t = loaded_type();
    if (!t) return FloatImage(display_window(), display_window(), {"A"});
    return compute_mattes(*t->ranks, {selection_}, {}, {"A"});
}

FloatImage ImageModel::matte_of(const IdSet& ids) const {
    const LoadedType* t = loaded_type();
    if (!t) return FloatImage(display_window(), display_window(), {"A"});
    return compute_mattes(*t->ranks, {ids}, {}, {"A"});
}

FloatImage ImageModel::preview(PreviewMode mode, bool highlight) const {
    const LoadedType* t = loaded_type();
    if (!t) return FloatImage(display_window(), display_window(), {"R", "G", "B"});
    return compute_preview(*t->ranks, mode, selection_.empty() || !highlight ? nullptr : &selection_);
}

void ImageModel::export_matte(const std::filesystem::path& path) const {
    if (!loaded_type())
        throw Error(path.string(), {}, "nothing to export: no Cryptomatte type is loaded");
    WriteOptions options;
    options.inputs = {path_};
    write_image(path, matte(), options);
}

}  // namespace cryptomatte::viewer
