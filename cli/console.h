// How the CLI talks to people: one error line per failure, graded exit codes.
#pragma once

#include "exit_code.h"

#include <cryptomatte/error.h>

#include <stdexcept>
#include <string>

namespace cryptomatte::cli {

// A command line that parses but asks for something impossible: exit code 2. Made from core's
// Error (an output pattern that does not fit the inputs), it keeps that error's text and code.
struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
    explicit UsageError(const Error& error) : std::runtime_error(error.what()), code(error.code()) {}
    std::string code;
};

// The CLI's way to do what an error refused, from its host hint: " (with -l)", " (--allow-half)".
inline std::string hint_text(const Error& error) {
    switch (error.hint()) {
        case HostHint::ChooseType: return " (with -l)";
        case HostHint::AllowHalfRanks: return " (--allow-half)";
        case HostHint::None: break;
    }
    return {};
}
// "FILE: TYPE: reason" and the hint, as the CLI prints an error.
inline std::string error_text(const Error& error) { return error.what() + hint_text(error); }

// "cryptomatte: error: FILE: TYPE: reason" on stderr.
void print_error(const Error& error);
void print_error(const std::string& message);
// "cryptomatte: warning: FILE: TYPE: message" on stderr.
void print_warnings(const Warnings& warnings);

}  // namespace cryptomatte::cli
