#include "run_command.h"

#include "synthetic_exr.h"

#include <fstream>
#include <sstream>
#include <sys/wait.h>

namespace cryptomatte::test {

namespace {

std::string shell_quote(const std::string& arg) {
    std::string quoted = "'";
    for (char c : arg) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return quoted + "'";
}

std::string slurp(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream buffer;
    buffer << in.rdbuf();
    return buffer.str();
}

}  // namespace

CommandResult run_command(const std::string& program, const std::vector<std::string>& args) {
    TempDir dir;
    std::string command = shell_quote(program);
    for (const std::string& arg : args) command += " " + shell_quote(arg);
    command += " </dev/null >" + shell_quote((dir / "out").string()) + " 2>" +
               shell_quote((dir / "err").string());
    const int status = std::system(command.c_str());
    CommandResult result;
    if (WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
    result.out = slurp(dir / "out");
    result.err = slurp(dir / "err");
    return result;
}

}  // namespace cryptomatte::test
