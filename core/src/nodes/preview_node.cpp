#include <cryptomatte/matte_list.h>
#include <cryptomatte/nodes/preview_node.h>

namespace cryptomatte {

PreviewNode::PreviewNode()
    : Node({
          // "layer" is the type's name; the parameter keeps the name saved node graphs use.
          string_param("layer", "", "Cryptomatte type; empty when there is one"),
          choice_param("mode", {"colors", "edges"}, "palette style"),
          string_param("matte_list", "", "selection to highlight"),
      }) {}

IdSet PreviewNode::selection(const Frame& input, Warnings* warnings) const {
    const LoadedType& type = input.cryptomatte(parameters().get_string("layer"));
    const Location where = input.where(type.name);
    return MatteList::parse(parameters().get_string("matte_list"), where).resolve(type.manifest.get(), warnings, where);
}

Frame PreviewNode::evaluate(std::span<const Frame* const> inputs, const std::optional<Box>& region,
                            int threads) const {
    check_inputs(inputs);
    const Frame& input = *inputs[0];
    const LoadedType& type = input.cryptomatte(parameters().get_string("layer"));
    const std::string& list = parameters().get_string("matte_list");
    const IdSet selected = selection(input);
    Frame output;
    output.source = input.source;
    output.image = compute_preview(
        *type.ranks, parameters().get_string("mode") == "edges" ? PreviewMode::Edges : PreviewMode::Colors,
        list.empty() ? nullptr : &selected, region, threads);
    return output;
}

}  // namespace cryptomatte
