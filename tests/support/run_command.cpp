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

// LeakSanitizer's exit-time tracer has crashed ("Tracer caught signal 11") on clean runs under
// load: a failure of the sanitizer, not of the program, so that run alone is repeated. A leak
// report ("detected memory leaks") or any other error is never repeated.
bool sanitizer_tracer_crashed(const CommandResult& result) {
    return result.exit_code != 0 &&
           result.err.find("LeakSanitizer has encountered a fatal error") != std::string::npos;
}

CommandResult run_once(const std::string& program, const std::vector<std::string>& args) {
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

}  // namespace

CommandResult run_command(const std::string& program, const std::vector<std::string>& args) {
    CommandResult result = run_once(program, args);
    for (int retry = 0; retry < 2 && sanitizer_tracer_crashed(result); ++retry)
        result = run_once(program, args);
    return result;
}

}  // namespace cryptomatte::test
