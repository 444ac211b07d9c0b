// The Cryptomatte keyer, at parity with the Nuke gizmo: a type, a matte list, the matte
// into a chosen channel, the preview with the selection highlighted, matte only, single
// selection, removal of the Cryptomatte data, unpremultiply and clamp.
#pragma once

#include <cryptomatte/matte_list.h>
#include <cryptomatte/node.h>

#include <optional>

namespace cryptomatte {

class Keyer : public Node {
public:
    // layer (the Cryptomatte type's name, ""), matte_list (""), output_channel ("A"), preview
    // ("colors" | "edges" | "none"), matte_only (false), single_selection (false),
    // remove_channels (false), unpremultiply (false), clamp (false).
    Keyer();

    std::string_view type_name() const noexcept override { return "Keyer"; }
    using Node::evaluate;
    Frame evaluate(std::span<const Frame* const> inputs, const std::optional<Box>& region = std::nullopt,
                   int threads = 0) const override;

    // The matte list resolved against the chosen type of `input`.
    IdSet selection(const Frame& input, Warnings* warnings = nullptr) const;

    enum class PickAction { Add, Remove };
    // The Nuke picker at (x, y), display coordinates. It walks the ranks as the gizmo does
    // and takes the first with an ID and coverage that is not yet selected (Add) or is
    // selected (Remove), so repeated clicks reach deeper ranks; then MatteList::add_id or
    // remove_id changes the list by exactly that ID. With single_selection, Add clears the
    // list first, even when the pick finds only background. Updates the matte_list
    // parameter and returns the entry added or removed.
    std::optional<MatteEntry> pick(const Frame& input, int x, int y, PickAction action);
};

}  // namespace cryptomatte
