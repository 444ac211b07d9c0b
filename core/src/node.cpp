#include <cryptomatte/node.h>
#include <cryptomatte/nodes/decryptomatte.h>
#include <cryptomatte/nodes/encryptomatte.h>
#include <cryptomatte/nodes/keyer.h>
#include <cryptomatte/nodes/preview.h>

#include <fmt/format.h>

namespace cryptomatte {

Frame Node::evaluate(const Frame& input, const std::optional<Box>& region, int threads) const {
    const Frame* inputs[] = {&input};
    return evaluate(inputs, region, threads);
}

void Node::check_inputs(std::span<const Frame* const> inputs) const {
    const auto names = input_names();
    bool ok = inputs.size() == names.size();
    for (const Frame* f : inputs) ok = ok && f != nullptr;
    if (!ok)
        throw Error(fmt::format("{}: expects {} input{} ({}), got {}", type_name(), names.size(),
                                names.size() == 1 ? "" : "s", fmt::join(names, ", "), inputs.size()));
}

std::vector<std::string> node_types() { return {"Keyer", "Decryptomatte", "Encryptomatte", "Preview"}; }

std::unique_ptr<Node> create_node(std::string_view type_name) {
    if (type_name == "Keyer") return std::make_unique<Keyer>();
    if (type_name == "Decryptomatte") return std::make_unique<Decryptomatte>();
    if (type_name == "Encryptomatte") return std::make_unique<Encryptomatte>();
    if (type_name == "Preview") return std::make_unique<PreviewNode>();
    throw Error(fmt::format("unknown node type '{}' (known: {})", type_name, fmt::join(node_types(), ", ")));
}

}  // namespace cryptomatte
