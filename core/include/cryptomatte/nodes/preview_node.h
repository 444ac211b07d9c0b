// The Preview node: the keyable colour image alone, optionally with a selection shown.
#pragma once

#include <cryptomatte/id_set.h>
#include <cryptomatte/node.h>

namespace cryptomatte {

class PreviewNode : public Node {
public:
    // layer (the Cryptomatte type's name, ""), mode ("colors" | "edges"), matte_list ("",
    // highlighted).
    PreviewNode();

    std::string_view type_name() const noexcept override { return "Preview"; }
    // The IDs matte_list highlights in the input's type, with the warnings for entries
    // that match nothing (as Keyer::selection).
    IdSet selection(const Frame& input, Warnings* warnings = nullptr) const;
    using Node::evaluate;
    Frame evaluate(std::span<const Frame* const> inputs, const std::optional<Box>& region = std::nullopt,
                   int threads = 0) const override;
};

}  // namespace cryptomatte
