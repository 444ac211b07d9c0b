#include "run_command.h"

#include "synthetic_exr.h"

#include <algorithm>
#include <fstream>
#include <optional>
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
// load: a failure of the sanitizer, not of the program. A leak report ("detected memory leaks")
// or any other error is never excused.
bool sanitizer_tracer_crashed(const CommandResult& result) {
    return result.exit_code != 0 &&
           result.err.find("LeakSanitizer has encountered a fatal error") != std::string::npos;
}

struct Run {
    CommandResult result;
    std::optional<int> finished;  // the exit code the program wrote when it had finished
};

Run run_once(const std::string& program, const std::vector<std::string>& args) {
    TempDir dir;
    const std::filesystem::path status = dir / "status";
    std::string command = "CRYPTOMATTE_EXIT_STATUS_FILE=" + shell_quote(status.string()) + " " + shell_quote(program);
    for (const std::string& arg : args) command += " " + shell_quote(arg);
    command += " </dev/null >" + shell_quote((dir / "out").string()) + " 2>" +
               shell_quote((dir / "err").string());
    const int code = std::system(command.c_str());
    Run run;
    if (WIFEXITED(code)) run.result.exit_code = WEXITSTATUS(code);
    run.result.out = slurp(dir / "out");
    run.result.err = slurp(dir / "err");
    if (std::filesystem::exists(status)) run.finished = std::stoi(slurp(status));
    return run;
}

}  // namespace

CommandResult run_command(const std::string& program, const std::vector<std::string>& args) {
    Run run = run_once(program, args);
    for (int retry = 0; retry < 2 && sanitizer_tracer_crashed(run.result); ++retry) {
        // The command had finished (the CLI wrote its exit code): its result stands, without the
        // sanitizer's lines. Run again, a command that wrote files would meet its own outputs.
        if (run.finished) {
            std::string& err = run.result.err;
            const std::size_t fatal = err.find("LeakSanitizer has encountered a fatal error");
            const std::size_t line = err.rfind('\n', fatal);
            err.erase(std::min(err.find("Tracer caught signal"), line == std::string::npos ? 0 : line + 1));
            run.result.exit_code = *run.finished;
            return run.result;
        }
        run = run_once(program, args);  // a program that does not say when it finished
    }
    return run.result;
}

}  // namespace cryptomatte::test
