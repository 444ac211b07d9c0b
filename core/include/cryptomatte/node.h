// The host-neutral compositing node: named parameters, frames in, a frame out, over a
// region and a thread count, so a host can ask for tiles; and the named, typed parameters
// every node has. Errors are cryptomatte::Error.
#pragma once

#include <cryptomatte/error.h>
#include <cryptomatte/frame.h>

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace cryptomatte {

// Named, typed node parameters with defaults, validation and JSON (de)serialisation, so
// every host (CLI flags, a JSON file, the viewer, Python) sets them the same way.
using ParamValue = std::variant<bool, int, double, std::string>;

// A parameter's value refused: "parameter 'NAME': PROBLEM", with both parts kept, so a host
// that names the parameter its own way (a CLI flag) says the problem alone.
class ParameterError : public Error {
public:
    ParameterError(std::string parameter, std::string problem);
    const std::string& parameter() const noexcept { return parameter_; }
    const std::string& problem() const noexcept { return problem_; }

private:
    std::string parameter_;
    std::string problem_;
};

enum class ParamKind { Bool, Int, Float, String, Choice };
const char* to_string(ParamKind kind) noexcept;

struct ParamSpec {
    std::string name;  // snake_case, as in JSON; CLI flags use dashes
    ParamKind kind = ParamKind::String;
    ParamValue default_value;
    std::string help;
    std::vector<std::string> choices;  // Choice only
    double min = -1e300;               // Int and Float only
    double max = 1e300;
};

ParamSpec bool_param(std::string name, bool default_value, std::string help);
ParamSpec int_param(std::string name, int default_value, int min, int max, std::string help);
ParamSpec float_param(std::string name, double default_value, double min, double max, std::string help);
ParamSpec string_param(std::string name, std::string default_value, std::string help);
ParamSpec choice_param(std::string name, std::vector<std::string> choices, std::string help);  // default: the first

class Parameters {
public:
    Parameters() = default;
    explicit Parameters(std::vector<ParamSpec> specs);

    const std::vector<ParamSpec>& specs() const noexcept { return specs_; }
    const ParamSpec& spec(std::string_view name) const;  // throws Error for unknown names

    // Throws Error("parameter 'name': reason") for an unknown name, a wrong type, a value
    // out of range or not among the choices. An int is accepted for a float.
    void set(std::string_view name, const ParamValue& value);
    // Parses text by the parameter's kind: "true"/"false"/"1"/"0", numbers, strings.
    void set_from_text(std::string_view name, std::string_view text);
    void reset();  // every parameter back to its default

    const ParamValue& get(std::string_view name) const;
    bool get_bool(std::string_view name) const;
    int get_int(std::string_view name) const;
    double get_float(std::string_view name) const;
    const std::string& get_string(std::string_view name) const;  // String and Choice

    // A JSON object of every parameter.
    std::string to_json() const;
    // Sets the parameters a JSON object names; others keep their value. Unknown keys and
    // wrong types are errors naming `source` (e.g. the params file).
    void from_json(std::string_view json, const std::string& source = {});

private:
    std::size_t index_of(std::string_view name) const;

    std::vector<ParamSpec> specs_;
    std::vector<ParamValue> values_;
};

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
