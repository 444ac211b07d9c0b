// cryptomatte: inspect Cryptomatte EXRs and extract mattes by name pattern.
#include "commands.h"
#include "console.h"
#include "usage.h"

#include <cryptomatte/image_io.h>
#include <cryptomatte/parallel.h>

#include <OpenEXR/OpenEXRConfig.h>
#include <OpenImageIO/oiioversion.h>

#include <fmt/format.h>

#include <cstdlib>
#include <fstream>
#include <iostream>
#include <vector>

namespace {

std::string version_text() {
    return fmt::format("cryptomatte {} (OpenEXR {}, OpenImageIO {})", CRYPTOMATTE_VERSION,
                       OPENEXR_VERSION_STRING, OIIO_VERSION_STRING);
}

// The footer of a command's --help: its own exit codes.
std::string exit_code_footer(const std::string& command) {
    if (command == "lint") return "Exit codes: 0 clean (infos only), 3 warnings only, 1 errors, 2 usage error.";
    if (command == "diff")
        return "Exit codes: 0 within tolerance, 3 warn-level differences only, 1 fail-level differences, "
               "4 could not compare, 2 usage error.";
    if (command == "names")
        return "Exit codes: 0 success, 1 failure or a pattern that matches nothing, 2 usage error.";
    return "Exit codes: 0 success, 1 failure, 2 usage error.";
}

int run(int argc, char** argv);

}  // namespace

// The exit code is also written to $CRYPTOMATTE_EXIT_STATUS_FILE when set: the tests' sanitized
// runs read it when LeakSanitizer's exit-time check crashed after the command had finished
// (tests/support/run_command.cpp), since rerunning a command that wrote files is not the same run.
int main(int argc, char** argv) {
    const int code = run(argc, argv);
    if (const char* path = std::getenv("CRYPTOMATTE_EXIT_STATUS_FILE"); path && *path) std::ofstream(path) << code;
    return code;
}

namespace {

int run(int argc, char** argv) {
    using namespace cryptomatte::cli;
    CLI::App app{"Inspect Cryptomatte EXRs and extract mattes by name pattern.", "cryptomatte"};
    app.require_subcommand(1);
    app.set_version_flag("--version", version_text());
    app.footer("Exit codes: 0 success, 1 failure, 2 usage error.\n"
               "Run 'cryptomatte COMMAND --help' for a command's options.");

    const std::vector<Command> commands = {
        add_info_command(app),    add_names_command(app),   add_pick_command(app),
        add_extract_command(app), add_decrypt_command(app), add_preview_command(app),
        add_lint_command(app),    add_key_command(app),     add_encrypt_command(app),
        add_diff_command(app),    add_prune_command(app),   add_repack_command(app),
        add_merge_command(app),   add_dataset_command(app),
    };

    for (const Command& command : commands) command.app->footer(exit_code_footer(command.app->get_name()));

    const auto parsed_command = [&commands] {
        for (const Command& command : commands)
            if (command.app->parsed()) return command.app->get_name();
        return std::string();
    };
    if (const auto stop = parse_command_line(app, argc, argv, "cryptomatte", parsed_command)) return *stop;

    // Ctrl-C or a farm's SIGTERM mid-write leaves no temporary file behind.
    cryptomatte::remove_unfinished_outputs_on_signals();
    // OpenEXR's own pool (compression, and the reader core falls back to), once, for every core;
    // --threads limits what each command takes from core's pool.
    cryptomatte::init_openexr_threads();
    for (const Command& command : commands)
        if (command.app->parsed()) {
            try {
                return command.run();
            } catch (const UsageError& e) {
                print_usage_error("cryptomatte", command.app->get_name(), e.what());
                return kUsage;
            } catch (const cryptomatte::Error& e) {
                print_error(e);
                return kFailure;
            } catch (const std::exception& e) {
                print_error(e.what());
                return kFailure;
            }
        }
    return kUsage;
}

}  // namespace
