// How the CLI talks to people: one error line per failure, graded exit codes.
#pragma once

#include "exit_code.h"

#include <cryptomatte/error.h>

#include <stdexcept>
#include <string>

namespace cryptomatte::cli {

// A command line that parses but asks for something impossible: exit code 2.
struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// "cryptomatte: error: FILE: TYPE: reason" on stderr.
void print_error(const Error& error);
void print_error(const std::string& message);
// "cryptomatte: warning: FILE: TYPE: message" on stderr.
void print_warnings(const Warnings& warnings);

}  // namespace cryptomatte::cli
