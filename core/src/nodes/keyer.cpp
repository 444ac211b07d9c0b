#include <cryptomatte/matte.h>
#include <cryptomatte/nodes/keyer.h>
#include <cryptomatte/nodes/preview_node.h>

#include <algorithm>

namespace cryptomatte {

namespace {

std::vector<ParamSpec> keyer_parameters() {
    return {
        // "layer" is the type's name; the parameter keeps the name saved node graphs use.
        string_param("layer", "", "Cryptomatte type; empty when there is one"),
        string_param("matte_list", "", "selection, in the matte-list grammar"),
        string_param("output_channel", "A", "channel that receives the matte"),
        choice_param("preview", {"colors", "edges", "none"}, "preview in R, G, B"),
        bool_param("matte_only", false, "the matte in R, G, B, A and the output channel"),
        bool_param("single_selection", false, "a pick replaces the selection"),
        bool_param("remove_channels", false, "drop the Cryptomatte data from the output"),
        bool_param("unpremultiply", false, "divide the matte by alpha where alpha is not 0"),
        bool_param("clamp", false, "clamp the matte to [0, 1]"),
    };
}

}  // namespace

Keyer::Keyer() : Node(keyer_parameters()) {}

IdSet Keyer::selection(const Frame& input, Warnings* warnings) const {
    const LoadedType& type = input.cryptomatte(parameters().get_string("layer"));
    const Location where = input.where(type.name);
    return MatteList::parse(parameters().get_string("matte_list"), where).resolve(type.manifest.get(), warnings, where);
}

Frame Keyer::evaluate(std::span<const Frame* const> inputs, const std::optional<Box>& region_,
                      int threads) const {
    check_inputs(inputs);
    const Frame& input = *inputs[0];
    const Parameters& p = parameters();
    const LoadedType& type = input.cryptomatte(p.get_string("layer"));
    const Box region = region_.value_or(input.display_window());
    const IdSet selected = selection(input);

    Frame output;
    output.source = input.source;
    output.image = input.image.cropped(region);
    output.image.display_window = input.display_window();
    if (!p.get_bool("remove_channels")) output.cryptomattes = input.cryptomattes;  // shares the ranks

    FloatImage matte = compute_mattes(*type.ranks, {selected}, {}, {}, region, threads);
    float* m = matte.plane(0);
    const std::size_t n = matte.plane_size();
    if (p.get_bool("unpremultiply")) {
        const auto alpha = output.image.find_channel("A");
        if (!alpha) throw Error(input.source.string(), type.name, "unpremultiply needs an alpha channel A in the input");
        const float* a = output.image.plane(*alpha);
        for (std::size_t i = 0; i < n; ++i)
            if (a[i] != 0.0f) m[i] /= a[i];
    }
    if (p.get_bool("clamp"))
        for (std::size_t i = 0; i < n; ++i) m[i] = std::clamp(m[i], 0.0f, 1.0f);

    const std::string& preview = p.get_string("preview");
    if (p.get_bool("matte_only")) {
        // The gizmo's matte only: the matte in R, G, B and A, whatever the output channel.
        for (const char* c : {"R", "G", "B", "A"}) std::copy_n(m, n, output.image.channel(c));
    } else if (preview != "none") {
        const FloatImage colours = compute_preview(
            *type.ranks, preview == "edges" ? PreviewMode::Edges : PreviewMode::Colors, &selected,
            region, threads);
        for (std::size_t c = 0; c < 3; ++c)
            std::copy_n(colours.plane(c), n, output.image.channel(colours.channels[c]));
    }
    // Last, so the matte wins when the output channel is one of R, G, B.
    std::copy_n(m, n, output.image.channel(p.get_string("output_channel")));
    return output;
}

std::optional<MatteEntry> Keyer::pick(const Frame& input, int x, int y, PickAction action) {
    const LoadedType& type = input.cryptomatte(parameters().get_string("layer"));
    const RankImage& ranks = *type.ranks;
    // Single selection clears the list first, as the gizmo does, so a pick on the background
    // deselects everything and repeated picks at one pixel always take the same rank.
    const bool replace = action == PickAction::Add && parameters().get_bool("single_selection");
    MatteList list = replace ? MatteList() : MatteList::parse(parameters().get_string("matte_list"));
    if (replace) parameters().set("matte_list", std::string());
    if (!ranks.window().contains(x, y)) return std::nullopt;
    const IdSet selected = list.resolve(type.manifest.get());

    // The gizmo's walk: the first rank not yet selected (Add) or selected (Remove), so repeated
    // clicks reach deeper ranks. Background (ID 0 or no coverage) is stepped over once; a
    // second one ends the walk.
    bool saw_background = false;
    for (std::size_t r = 0; r < ranks.rank_count(); ++r) {
        const Id id = ranks.id_at(x, y, r);
        if (id_to_float(id) == 0.0f || ranks.coverage_at(x, y, r) == 0.0f) {
            if (saw_background) break;
            saw_background = true;
            continue;
        }
        if ((selected.count(id) != 0) == (action == PickAction::Add)) continue;
        const MatteEntry entry = action == PickAction::Add ? list.add_id(id, type.manifest.get())
                                                           : list.remove_id(id, type.manifest.get());
        parameters().set("matte_list", list.format());
        return entry;
    }
    return std::nullopt;
}

}  // namespace cryptomatte
