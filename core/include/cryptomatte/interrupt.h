// Interrupted runs leave nothing behind. Every output is written to a hidden temporary file
// beside its target and renamed into place when whole (image_io.h); a process killed by Ctrl-C
// or a farm's SIGTERM would leave that temporary behind, gigabytes of it for --all at 4K.
#pragma once

namespace cryptomatte {

// For hosts that may be interrupted (a command line, a farm job), once at start: SIGINT,
// SIGTERM and SIGHUP then remove the temporary files of the outputs still being written, and
// the process ends by that signal, as it would have. Outputs already renamed into place are
// whole and stay. Hosts with signal handling of their own (Python, a GUI) do not call it.
void remove_unfinished_outputs_on_signals();

}  // namespace cryptomatte
