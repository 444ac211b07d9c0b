// Encryptomatte, as Psyop's gizmo: builds a Cryptomatte type from mattes and names, or adds
// a named matte to an existing type. A new type starts as background ID 0 at coverage 1.
// "over": existing coverages scale by (1 - m) and the new ID gets m. "under": the new ID
// gets m (1 - c), c the existing non-background coverage, taken from the background.
// Ranks are re-sorted (ties to the smaller ID) and cut to the chosen depth.
#pragma once

#include <cryptomatte/node.h>

namespace cryptomatte {

class Encryptomatte : public Node {
public:
    // layer (the Cryptomatte type's name, "CryptoObject"), name (required), matte_channel
    // ("A"), merge ("over" | "under"), ranks (6, 1..64).
    Encryptomatte();

    std::string_view type_name() const noexcept override { return "Encryptomatte"; }
    // Inputs: the image that holds (or will hold) the type, and the image with the matte.
    std::vector<std::string> input_names() const override { return {"image", "matte"}; }
    using Node::evaluate;
    Frame evaluate(std::span<const Frame* const> inputs, const std::optional<Box>& region = std::nullopt,
                   int threads = 0) const override;
};

}  // namespace cryptomatte
