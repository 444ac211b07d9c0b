// cryptomatte: inspect Cryptomatte EXRs and extract mattes by name pattern.
#include "commands.h"
#include "console.h"

#include <cryptomatte/parallel.h>

#include <OpenEXR/OpenEXRConfig.h>
#include <OpenImageIO/oiioversion.h>

#include <fmt/format.h>

#include <iostream>
#include <vector>

namespace {

std::string version_text() {
    return fmt::format("cryptomatte {} (OpenEXR {}, OpenImageIO {})", CRYPTOMATTE_VERSION,
                       OPENEXR_VERSION_STRING, OIIO_VERSION_STRING);
}

// One line naming the command and its own --help.
std::string usage_text(const std::string& command, const std::string& message) {
    if (command.empty()) return fmt::format("{}; see 'cryptomatte --help'", message);
    return fmt::format("{}: {}; see 'cryptomatte {} --help'", command, message, command);
}

// CLI11's texts, reworded to say which option is wrong and what is wrong with it.
std::string parse_error_text(const CLI::ParseError& e) {
    std::string text = e.what();
    if (dynamic_cast<const CLI::ExcludesError*>(&e)) {
        const auto at = text.find(" excludes ");
        if (at != std::string::npos)
            return fmt::format("{} and {} cannot be used together", text.substr(0, at), text.substr(at + 10));
    }
    if (dynamic_cast<const CLI::ArgumentMismatch*>(&e)) {
        const auto at = text.find(": At Most 1 required but received ");
        if (at != std::string::npos) return fmt::format("{} may be given only once", text.substr(0, at));
    }
    if (dynamic_cast<const CLI::ConversionError*>(&e) || dynamic_cast<const CLI::ValidationError*>(&e)) {
        // "--ranks: Value abc not in range ..." and "Could not convert: --ranks = abc" alike.
        const std::string could_not = "Could not convert: ";
        if (text.starts_with(could_not)) text = text.substr(could_not.size());
    }
    return text;
}

// The footer of a command's --help: its own exit codes.
std::string exit_code_footer(const std::string& command) {
    if (command == "lint") return "Exit codes: 0 clean (infos only), 3 warnings only, 1 errors, 2 usage error.";
    if (command == "names")
        return "Exit codes: 0 success, 1 failure or a pattern that matches nothing, 2 usage error.";
    return "Exit codes: 0 success, 1 failure, 2 usage error.";
}

}  // namespace

int main(int argc, char** argv) {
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
    };

    for (const Command& command : commands) command.app->footer(exit_code_footer(command.app->get_name()));

    if (argc < 2) {
        std::cerr << app.help();
        return kUsage;
    }
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::string name;
        for (const Command& command : commands)
            if (command.app->parsed()) name = command.app->get_name();
        const std::string first = argv[1];
        if (name.empty() && !first.starts_with("-"))
            print_error(usage_text(name, fmt::format("unknown command '{}'", first)));
        else
            print_error(usage_text(name, parse_error_text(e)));
        return kUsage;
    }

    // OpenEXR's own pool (compression, and the reader core falls back to), once, for every core;
    // --threads limits what each command takes from core's pool.
    cryptomatte::init_openexr_threads();
    for (const Command& command : commands)
        if (command.app->parsed()) {
            try {
                return command.run();
            } catch (const UsageError& e) {
                print_error(usage_text(command.app->get_name(), e.what()));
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
