#include <cryptomatte/node.h>
#include <cryptomatte/nodes/decryptomatte.h>
#include <cryptomatte/nodes/encryptomatte.h>
#include <cryptomatte/nodes/keyer.h>
#include <cryptomatte/nodes/preview_node.h>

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

namespace {

// The registry: every node type once, by the name hosts and parameter files use.
struct Registered {
    const char* name;
    std::unique_ptr<Node> (*make)();
};

template <typename T>
std::unique_ptr<Node> make() {
    return std::make_unique<T>();
}

constexpr Registered kNodes[] = {
    {"Keyer", make<Keyer>},
    {"Decryptomatte", make<Decryptomatte>},
    {"Encryptomatte", make<Encryptomatte>},
    {"Preview", make<PreviewNode>},
};

}  // namespace

std::vector<std::string> node_types() {
    std::vector<std::string> names;
    for (const Registered& r : kNodes) names.emplace_back(r.name);
    return names;
}

std::unique_ptr<Node> create_node(std::string_view type_name) {
    for (const Registered& r : kNodes)
        if (type_name == r.name) return r.make();
    throw Error(fmt::format("unknown node type '{}' (known: {})", type_name, fmt::join(node_types(), ", ")));
}

}  // namespace cryptomatte
