#include "console.h"

#include <fmt/format.h>

#include <cstdio>

namespace cryptomatte::cli {

void print_error(const Error& error) { print_error(error_text(error)); }

void print_error(const std::string& message) {
    fmt::print(stderr, "cryptomatte: error: {}\n", message);
}

void print_warnings(const Warnings& warnings) {
    for (const Warning& w : warnings) fmt::print(stderr, "cryptomatte: warning: {}\n", w.text());
}

}  // namespace cryptomatte::cli
