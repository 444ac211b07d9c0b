#include <cryptomatte/error.h>
#include <cryptomatte/node.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <charconv>
#include <cmath>

namespace cryptomatte {

ParameterError::ParameterError(std::string parameter, std::string problem)
    : Error({}, {}, fmt::format("parameter '{}': {}", parameter, problem), "bad-parameter"),
      parameter_(std::move(parameter)),
      problem_(std::move(problem)) {}

namespace {

ParameterError parameter_error(std::string_view name, const std::string& reason) {
    return ParameterError(std::string(name), reason);
}

const char* value_kind(const ParamValue& v) {
    switch (v.index()) {
        case 0: return "bool";
        case 1: return "int";
        case 2: return "float";
        default: return "string";
    }
}

}  // namespace

const char* to_string(ParamKind kind) noexcept {
    switch (kind) {
        case ParamKind::Bool: return "bool";
        case ParamKind::Int: return "int";
        case ParamKind::Float: return "float";
        case ParamKind::String: return "string";
        case ParamKind::Choice: return "choice";
    }
    return "unknown";
}

ParamSpec bool_param(std::string name, bool default_value, std::string help) {
    ParamSpec s;
    s.name = std::move(name);
    s.kind = ParamKind::Bool;
    s.default_value = default_value;
    s.help = std::move(help);
    return s;
}

ParamSpec int_param(std::string name, int default_value, int min, int max, std::string help) {
    ParamSpec s = bool_param(std::move(name), false, std::move(help));
    s.kind = ParamKind::Int;
    s.default_value = default_value;
    s.min = min;
    s.max = max;
    return s;
}

ParamSpec float_param(std::string name, double default_value, double min, double max, std::string help) {
    ParamSpec s = bool_param(std::move(name), false, std::move(help));
    s.kind = ParamKind::Float;
    s.default_value = default_value;
    s.min = min;
    s.max = max;
    return s;
}

ParamSpec string_param(std::string name, std::string default_value, std::string help) {
    ParamSpec s = bool_param(std::move(name), false, std::move(help));
    s.kind = ParamKind::String;
    s.default_value = std::move(default_value);
    return s;
}

ParamSpec choice_param(std::string name, std::vector<std::string> choices, std::string help) {
    ParamSpec s = string_param(std::move(name), choices.at(0), std::move(help));
    s.kind = ParamKind::Choice;
    s.choices = std::move(choices);
    return s;
}

Parameters::Parameters(std::vector<ParamSpec> specs) : specs_(std::move(specs)) { reset(); }

void Parameters::reset() {
    values_.clear();
    for (const ParamSpec& s : specs_) values_.push_back(s.default_value);
}

std::size_t Parameters::index_of(std::string_view name) const {
    for (std::size_t i = 0; i < specs_.size(); ++i)
        if (specs_[i].name == name) return i;
    std::string known;
    for (const ParamSpec& s : specs_) known += (known.empty() ? "" : ", ") + s.name;
    throw parameter_error(name, fmt::format("unknown parameter (known: {})", known));
}

const ParamSpec& Parameters::spec(std::string_view name) const { return specs_[index_of(name)]; }

void Parameters::set(std::string_view name, const ParamValue& value) {
    const std::size_t i = index_of(name);
    const ParamSpec& s = specs_[i];
    ParamValue v = value;
    if (s.kind == ParamKind::Float && std::holds_alternative<int>(v))
        v = static_cast<double>(std::get<int>(v));
    const bool type_ok = (s.kind == ParamKind::Bool && std::holds_alternative<bool>(v)) ||
                         (s.kind == ParamKind::Int && std::holds_alternative<int>(v)) ||
                         (s.kind == ParamKind::Float && std::holds_alternative<double>(v)) ||
                         ((s.kind == ParamKind::String || s.kind == ParamKind::Choice) &&
                          std::holds_alternative<std::string>(v));
    if (!type_ok)
        throw parameter_error(name, fmt::format("expected {}, got {}", to_string(s.kind), value_kind(v)));
    if (s.kind == ParamKind::Int || s.kind == ParamKind::Float) {
        const double x = s.kind == ParamKind::Int ? std::get<int>(v) : std::get<double>(v);
        if (!std::isfinite(x) || x < s.min || x > s.max)
            throw parameter_error(name, fmt::format("{} is outside [{}, {}]", x, s.min, s.max));
    }
    if (s.kind == ParamKind::Choice) {
        const auto& text = std::get<std::string>(v);
        bool found = false;
        for (const std::string& c : s.choices) found |= c == text;
        if (!found)
            throw parameter_error(name, fmt::format("'{}' is not one of: {}", text, fmt::join(s.choices, ", ")));
    }
    values_[i] = std::move(v);
}

void Parameters::set_from_text(std::string_view name, std::string_view text) {
    const ParamSpec& s = spec(name);
    switch (s.kind) {
        case ParamKind::Bool:
            if (text == "true" || text == "1" || text == "on" || text == "yes") return set(name, true);
            if (text == "false" || text == "0" || text == "off" || text == "no") return set(name, false);
            throw parameter_error(name, fmt::format("'{}' is not a boolean (true or false)", text));
        case ParamKind::Int: {
            int v = 0;
            const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
            if (ec != std::errc() || end != text.data() + text.size())
                throw parameter_error(name, fmt::format("'{}' is not an integer", text));
            return set(name, v);
        }
        case ParamKind::Float: {
            double v = 0;
            const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
            if (ec != std::errc() || end != text.data() + text.size())
                throw parameter_error(name, fmt::format("'{}' is not a number", text));
            return set(name, v);
        }
        case ParamKind::String:
        case ParamKind::Choice: return set(name, std::string(text));
    }
}

const ParamValue& Parameters::get(std::string_view name) const { return values_[index_of(name)]; }
bool Parameters::get_bool(std::string_view name) const { return std::get<bool>(get(name)); }
int Parameters::get_int(std::string_view name) const { return std::get<int>(get(name)); }
double Parameters::get_float(std::string_view name) const { return std::get<double>(get(name)); }
const std::string& Parameters::get_string(std::string_view name) const {
    return std::get<std::string>(get(name));
}

std::string Parameters::to_json() const {
    nlohmann::ordered_json out = nlohmann::ordered_json::object();
    for (std::size_t i = 0; i < specs_.size(); ++i)
        std::visit([&](const auto& v) { out[specs_[i].name] = v; }, values_[i]);
    return out.dump(2);
}

void Parameters::from_json(std::string_view json, const std::string& source) {
    nlohmann::json parsed;
    try {
        parsed = nlohmann::json::parse(json);
    } catch (const nlohmann::json::parse_error& e) {
        throw Error(source, {}, fmt::format("parameters are not valid JSON at byte {}", e.byte));
    }
    if (!parsed.is_object()) throw Error(source, {}, "parameters must be a JSON object");
    for (const auto& [key, value] : parsed.items()) {
        try {
            if (value.is_boolean()) set(key, value.get<bool>());
            else if (value.is_number_integer()) {
                const auto big = value.get<long long>();
                if (big < -2147483647LL || big > 2147483647LL)
                    throw parameter_error(key, "integer out of range");
                set(key, static_cast<int>(big));
            } else if (value.is_number()) set(key, value.get<double>());
            else if (value.is_string()) set(key, value.get<std::string>());
            else throw parameter_error(key, fmt::format("unsupported JSON {}", value.type_name()));
        } catch (const Error& e) {
            throw e.with_context(source);
        }
    }
}

}  // namespace cryptomatte
