// Core's own checks as CLI11 validators: a value core would refuse is a usage error while the
// command line is parsed (exit 2, before any work), in core's words; CLI11 names the option.
#pragma once

#include <cryptomatte/error.h>

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <utility>

namespace cryptomatte::cli {

// `check` throws cryptomatte::Error for a value it refuses; `what` names the kind of value in
// the help text ("frame range").
inline CLI::Validator core_check(std::function<void(const std::string&)> check, std::string what) {
    return CLI::Validator(
        [check = std::move(check)](std::string& text) -> std::string {
            try {
                check(text);
                return {};
            } catch (const Error& e) {
                return e.reason();
            }
        },
        "", std::move(what));
}

}  // namespace cryptomatte::cli
