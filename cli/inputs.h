// The options every file-taking command shares (a sequence pattern, --frames, threads,
// --fail-fast, --quiet) and the batch they turn into.
#pragma once

#include "batch.h"

#include <CLI/CLI.hpp>

#include <cryptomatte/file.h>
#include <cryptomatte/image_io.h>
#include <cryptomatte/sequence.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace cryptomatte::cli {

struct InputOptions {
    std::string frames;  // --frames 1001-1100x2
    int threads = 0;
    int parallel_frames = 0;
    bool fail_fast = false;
    bool quiet = false;
    bool verbose = false;  // -v, --verbose: which fast paths read and wrote, and why one declined
    bool strict = false;  // --strict: warnings are errors
    bool skip_existing = false;  // --skip-existing, on commands that write images
};

// --skip-existing, for the commands that write one or more images per frame.
void add_skip_existing_option(CLI::App* cmd, InputOptions& options);
// With --skip-existing, true (and a note on stderr) when every output of the frame is
// finished (output_complete); the frame is then left alone.
bool skip_finished(FrameContext& context, const InputOptions& options,
                   const std::vector<std::filesystem::path>& outputs);

void add_input_options(CLI::App* cmd, InputOptions& options);

// How files are opened: --allow-half (decode half-float ranks anyway) and --no-manifest (read
// the pixels without the manifest, e.g. a broken one: names are hashed, wildcards match nothing).
void add_open_options(CLI::App* cmd, OpenOptions& options);

// Every frame of every input text (a file or a sequence pattern), in order.
struct Inputs {
    std::vector<SequenceFrame> frames;
    bool any_sequence = false;
};
// A sequence found on disk with frames missing between its first and last is said: a warning
// ("shot.####.exr: 2 frames missing in 1001-1004: 1002-1003; --frames chooses the frames"), or
// with --strict an Error before any work (code "missing-frames"); `warn_of_missing` false for
// commands that report it themselves (lint's finding).
Inputs resolve_inputs(const std::vector<std::string>& texts, const InputOptions& options, bool warn_of_missing = true);

BatchOptions batch_options(const InputOptions& options, const Inputs& inputs, std::string label);

// The output path for each input frame, for an output pattern with the same syntax; a pattern
// whose frame token does not fit the inputs is a UsageError (exit 2).
std::vector<std::filesystem::path> resolve_outputs(const std::string& output, const Inputs& inputs);

// Refuses, as a usage error (exit 2, before any work), an output option whose extension is
// unknown or whose format cannot hold what `what` writes (core's check_output_format).
ImageFormat check_output_option(const std::string& output, std::string_view what,
                                const OutputContent& content = {});

// Error context: the frame's path.
std::string frame_label(const SequenceFrame& frame);

}  // namespace cryptomatte::cli
