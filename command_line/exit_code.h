// The exit codes of the command-line programs, cryptomatte and cryptomatte-render: one list,
// since scripts and farm jobs read them (docs/cli.md). Header-only, like usage.h, in command_line/ for both programs.
#pragma once

namespace cryptomatte::cli {

enum ExitCode : int {
    kSuccess = 0,       // the output is exactly what was asked for
    kFailure = 1,       // a file could not be read or written, a frame failed, --strict;
                        // diff: fail-level differences
    kUsage = 2,         // the command line is wrong; nothing was done
    kWarningsOnly = 3,  // lint: warnings, no errors; diff: warn-level differences only
    kNotCompared = 4,   // diff: a file or frame could not be compared (unreadable, missing)
};

}  // namespace cryptomatte::cli
