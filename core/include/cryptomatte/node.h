// The host-neutral compositing node: named parameters, frames in, a frame out, over a
// region and a thread count, so a host can ask for tiles. Errors are cryptomatte::Error.
#pragma once

#include <cryptomatte/frame.h>
#include <cryptomatte/parameters.h>

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace cryptomatte {

class Node {
public:
    virtual ~Node() = default;

    virtual std::string_view type_name() const noexcept = 0;
    // How many input frames evaluate() expects, and what each one is.
    virtual std::vector<std::string> input_names() const { return {"image"}; }

    Parameters& parameters() noexcept { return parameters_; }
    const Parameters& parameters() const noexcept { return parameters_; }

    // `region` is in display coordinates; by default the first input's display window.
    // threads = 0 uses every core.
    virtual Frame evaluate(std::span<const Frame* const> inputs,
                           const std::optional<Box>& region = std::nullopt,
                           int threads = 0) const = 0;

    // Convenience for one-input nodes.
    Frame evaluate(const Frame& input, const std::optional<Box>& region = std::nullopt,
                   int threads = 0) const;

protected:
    explicit Node(std::vector<ParamSpec> specs) : parameters_(std::move(specs)) {}
    // Throws Error unless exactly input_names().size() non-null inputs are given.
    void check_inputs(std::span<const Frame* const> inputs) const;

private:
    Parameters parameters_;
};

// "Keyer", "Decryptomatte", "Encryptomatte", "Preview".
std::vector<std::string> node_types();
std::unique_ptr<Node> create_node(std::string_view type_name);  // throws Error for unknown

}  // namespace cryptomatte
