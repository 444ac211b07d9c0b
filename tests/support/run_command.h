// Test support: runs a program with arguments (no shell interpretation of them) and
// captures its exit code, stdout and stderr.
#pragma once

#include <string>
#include <vector>

namespace cryptomatte::test {

struct CommandResult {
    int exit_code = -1;  // -1 when the program died from a signal
    std::string out;
    std::string err;
};

CommandResult run_command(const std::string& program, const std::vector<std::string>& args);

}  // namespace cryptomatte::test
