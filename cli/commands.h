// The subcommands. Each registers its options on the app and returns it with the
// action to run when it is chosen; every action is a thin host over cryptomatte::core.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>

namespace cryptomatte::cli {

struct Command {
    CLI::App* app = nullptr;    // the subcommand, to know whether it was chosen
    std::function<int()> run;  // returns the exit code
};

Command add_info_command(CLI::App& app);
Command add_names_command(CLI::App& app);
Command add_pick_command(CLI::App& app);
Command add_extract_command(CLI::App& app);
Command add_decrypt_command(CLI::App& app);
Command add_preview_command(CLI::App& app);
Command add_lint_command(CLI::App& app);
Command add_key_command(CLI::App& app);
Command add_encrypt_command(CLI::App& app);
Command add_diff_command(CLI::App& app);
Command add_prune_command(CLI::App& app);
Command add_repack_command(CLI::App& app);
Command add_merge_command(CLI::App& app);
Command add_dataset_command(CLI::App& app);

}  // namespace cryptomatte::cli
