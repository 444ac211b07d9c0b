// How the command-line programs (cryptomatte and cryptomatte-render) parse their arguments and
// report usage errors: one line that names the program, the command and its own --help, with
// CLI11's texts reworded to say which option is wrong. Header-only, in command_line/, so that
// the renderer shares it without the CLI's own code.
#pragma once

#include "exit_code.h"

#include <CLI/CLI.hpp>
#include <cryptomatte/error.h>
#include <fmt/format.h>

#include <cstdio>
#include <functional>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace cryptomatte::cli {

// "[COMMAND: ]MESSAGE; see 'PROGRAM [COMMAND ]--help'".
inline std::string usage_text(const std::string& program, const std::string& command, const std::string& message) {
    if (command.empty()) return fmt::format("{}; see '{} --help'", message, program);
    return fmt::format("{}: {}; see '{} {} --help'", command, message, program, command);
}

inline void print_usage_error(const std::string& program, const std::string& command, const std::string& message) {
    fmt::print(stderr, "{}: error: {}\n", program, usage_text(program, command, message));
}

// "; did you mean --select?" for an unknown option a typo away from one of `app`'s, else "".
inline std::string option_suggestion(const std::string& unknown, const CLI::App* app) {
    if (!app || !unknown.starts_with("--")) return {};
    std::vector<std::string> options;
    for (const CLI::Option* o : app->get_options())
        for (const std::string& name : o->get_lnames()) options.push_back("--" + name);
    const std::string wanted = unknown.substr(0, unknown.find('='));
    const std::vector<std::string> near = similar_names(wanted, options);
    return near.empty() ? std::string() : fmt::format("; did you mean {}?", or_list(near));
}

// CLI11's texts, reworded to say which option is wrong and what is wrong with it; `app` is the
// command being parsed, whose options an unknown one is compared with.
inline std::string parse_error_text(const CLI::ParseError& e, const CLI::App* app = nullptr) {
    std::string text = e.what();
    if (dynamic_cast<const CLI::ExtrasError*>(&e)) {
        // "The following argument was not expected: --selct"
        const auto colon = text.rfind(": ");
        if (colon != std::string::npos) {
            std::istringstream words(text.substr(colon + 2));
            for (std::string word; words >> word;)
                if (const std::string suggestion = option_suggestion(word, app); !suggestion.empty())
                    return text + suggestion;
        }
    }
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
            print_usage_error(program, name,
                              parse_error_text(e, name.empty() ? &app : app.get_subcommand(name)));
        return kUsage;
    }
    return std::nullopt;
}

}  // namespace cryptomatte::cli
