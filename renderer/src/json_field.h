// Internal: a JSON value with its place in the file (a JSON pointer), so that every scene
// error names the file and the field, and unknown keys are caught (pbrt reports unused
// parameters for the same reason: typos).
#pragma once

#include <cryptomatte/error.h>
#include <cryptomatte/render/math.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace cryptomatte::render::detail {

class Field {
public:
    Field(const nlohmann::json& value, std::string pointer, const std::string& file)
        : value_(&value), pointer_(std::move(pointer)), file_(&file) {}

    const std::string& pointer() const noexcept { return pointer_; }
    const nlohmann::json& json() const noexcept { return *value_; }

    [[noreturn]] void fail(const std::string& reason) const {
        throw Error(*file_, pointer_.empty() ? "/" : pointer_, reason);
    }

    // An object whose keys are all among `known`.
    void expect_keys(std::initializer_list<std::string_view> known) const {
        if (!value_->is_object()) fail(fmt::format("expected an object, not {}", kind()));
        for (const auto& [key, unused] : value_->items()) {
            bool found = false;
            for (std::string_view k : known) found |= key == k;
            if (found) continue;
            std::string list;
            for (std::string_view k : known) list += (list.empty() ? "" : ", ") + std::string(k);
            child(key).fail(fmt::format("unknown key '{}' (expected one of: {})", key, list));
        }
    }

    bool has(std::string_view key) const {
        return value_->is_object() && value_->contains(std::string(key));
    }
    std::optional<Field> find(std::string_view key) const {
        if (!has(key)) return std::nullopt;
        return child(std::string(key));
    }
    Field operator[](std::string_view key) const {
        if (!has(key)) {
            Field missing = child(std::string(key));
            missing.fail("is required");
        }
        return child(std::string(key));
    }

    std::vector<Field> items() const {
        if (!value_->is_array()) fail(fmt::format("expected an array, not {}", kind()));
        std::vector<Field> out;
        for (std::size_t i = 0; i < value_->size(); ++i)
            out.emplace_back((*value_)[i], pointer_ + "/" + std::to_string(i), *file_);
        return out;
    }

    double number() const {
        if (!value_->is_number()) fail(fmt::format("expected a number, not {}", kind()));
        return value_->get<double>();
    }
    double number(double lo, double hi) const {
        const double v = number();
        if (!(v >= lo && v <= hi))
            fail(fmt::format("{:g} is out of range [{:g}, {:g}]", v, lo, hi));
        return v;
    }
    double positive() const {
        const double v = number();
        if (!(v > 0.0) || !std::isfinite(v)) fail(fmt::format("{:g} must be positive", v));
        return v;
    }
    int integer(long long lo, long long hi) const {
        if (!value_->is_number_integer()) fail(fmt::format("expected an integer, not {}", kind()));
        const long long v = value_->get<long long>();
        if (v < lo || v > hi) fail(fmt::format("{} is out of range [{}, {}]", v, lo, hi));
        return static_cast<int>(v);
    }
    bool boolean() const {
        if (!value_->is_boolean()) fail(fmt::format("expected true or false, not {}", kind()));
        return value_->get<bool>();
    }
    std::string string() const {
        if (!value_->is_string()) fail(fmt::format("expected a string, not {}", kind()));
        return value_->get<std::string>();
    }
    // One of `choices`.
    template <typename Choices = std::initializer_list<std::string_view>>
    std::string choice(const Choices& choices) const {
        const std::string v = string();
        std::string list;
        for (std::string_view c : choices) {
            if (v == c) return v;
            list += (list.empty() ? "'" : ", '") + std::string(c) + "'";
        }
        fail(fmt::format("'{}' is not one of {}", v, list));
    }
    Vec3 vec3() const {
        const std::vector<Field> parts = items();
        if (parts.size() != 3) fail(fmt::format("expected 3 numbers, not {}", parts.size()));
        return {parts[0].number(), parts[1].number(), parts[2].number()};
    }
    bool is_string() const noexcept { return value_->is_string(); }
    bool is_number() const noexcept { return value_->is_number(); }
    bool is_object() const noexcept { return value_->is_object(); }

private:
    Field child(const std::string& key) const {
        // JSON pointer escaping: '~' is "~0" and '/' is "~1".
        std::string escaped;
        for (char c : key) {
            if (c == '~')
                escaped += "~0";
            else if (c == '/')
                escaped += "~1";
            else
                escaped += c;
        }
        static const nlohmann::json kNull;
        const auto it = value_->is_object() ? value_->find(key) : value_->end();
        return Field(it != value_->end() ? *it : kNull, pointer_ + "/" + escaped, *file_);
    }
    std::string kind() const {
        if (value_->is_null()) return "null";
        if (value_->is_boolean()) return "a boolean";
        if (value_->is_number()) return "a number";
        if (value_->is_string()) return "a string";
        if (value_->is_array()) return "an array";
        return "an object";
    }

    const nlohmann::json* value_;
    std::string pointer_;
    const std::string* file_;
};

}  // namespace cryptomatte::render::detail
