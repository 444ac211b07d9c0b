// How the command-line programs (cryptomatte and cryptomatte-render) parse their arguments and
// report usage errors: one line that names the program, the command and its own --help, with
// CLI11's texts reworded to say which option is wrong. Header-only, so that the renderer, which
// builds without the rest of the CLI, shares it.
#pragma once

#include "exit_code.h"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cstdio>
#include <functional>
#include <iostream>
#include <optional>
#include <string>

namespace cryptomatte::cli {

// "[COMMAND: ]MESSAGE; see 'PROGRAM [COMMAND ]--help'".
inline std::string usage_text(const std::string& program, const std::string& command, const std::string& message) {
    if (command.empty()) return fmt::format("{}; see '{} --help'", message, program);
    return fmt::format("{}: {}; see '{} {} --help'", command, message, program, command);
}

inline void print_usage_error(const std::string& program, const std::string& command, const std::string& message) {
    fmt::print(stderr, "{}: error: {}\n", program, usage_text(program, command, message));
}

// CLI11's texts, reworded to say which option is wrong and what is wrong with it.
inline std::string parse_error_text(const CLI::ParseError& e) {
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

// Parses the command line. Returns the exit code when the program should stop here: after
// --help or --version (0), or after a usage error, printed as one line (2); nullopt to go on.
// `command` names the subcommand being parsed, for programs that have them.
inline std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv, const std::string& program,
                                             const std::function<std::string()>& command = {}) {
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
        const std::string name = command ? command() : std::string();
        const std::string first = argv[1];
        if (name.empty() && !app.get_subcommands({}).empty() && !first.starts_with("-"))
            print_usage_error(program, name, fmt::format("unknown command '{}'", first));
        else
            print_usage_error(program, name, parse_error_text(e));
        return kUsage;
    }
    return std::nullopt;
}

}  // namespace cryptomatte::cli
