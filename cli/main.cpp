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
        print_error(e.what());
        std::cerr << "Run 'cryptomatte --help' for usage.\n";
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
                print_error(e.what());
                std::cerr << "Run 'cryptomatte " << command.app->get_name() << " --help' for usage.\n";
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
