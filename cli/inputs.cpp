#include "inputs.h"
#include "validators.h"

#include "console.h"

#include <fmt/format.h>

namespace cryptomatte::cli {

void add_input_options(CLI::App* cmd, InputOptions& options) {
    cmd->add_option("--frames", options.frames,
                    "Frames of a sequence pattern (name.####.exr, name.%04d.exr): 1001-1100, "
                    "1001-1100x2, 1,5,10-20; default: the frames on disk")
        ->check(core_check([](const std::string& text) { FrameRange::parse(text); }, "frame range"));
    cmd->add_option("-j,--threads", options.threads, "Threads (0: all cores)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--parallel-frames", options.parallel_frames,
                    "Frames processed at once (0: automatic)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_flag("--fail-fast", options.fail_fast, "Stop at the first bad frame");
    cmd->add_flag("-q,--quiet", options.quiet, "No progress bar");
    cmd->add_flag("-v,--verbose", options.verbose,
                  "Say which fast path read and wrote each file, and why one declined (docs/performance.md)");
    cmd->add_flag("--strict", options.strict,
                  "Any warning is an error: exit 1 and no output (the farm setting)");
}

void add_open_options(CLI::App* cmd, OpenOptions& options) {
    cmd->add_flag("--allow-half", options.allow_half_ranks,
                  "Decode half-float rank channels anyway (IDs may not match)");
    cmd->add_flag_callback("--no-manifest", [&options] { options.load_manifests = false; },
                           "Ignore the manifest: names are hashed, wildcards match nothing");
}

void add_skip_existing_option(CLI::App* cmd, InputOptions& options) {
    cmd->add_flag("--skip-existing", options.skip_existing,
                  "Leave alone a frame whose outputs exist and read back complete (a retried farm task); "
                  "partial files are redone");
}

bool skip_finished(FrameContext& context, const InputOptions& options,
                   const std::vector<std::filesystem::path>& outputs) {
    if (!options.skip_existing || outputs.empty()) return false;
    for (const std::filesystem::path& p : outputs)
        if (!output_complete(p)) return false;
    for (const std::filesystem::path& p : outputs)
        context.err(fmt::format("cryptomatte: {}: exists and is complete; skipped (--skip-existing)\n", p.string()));
    return true;
}

namespace {

// Frames missing from a sequence found on disk are said, never skipped in silence: a warning,
// or with --strict an error before any work.
void warn_of_gaps(const std::string& text, const std::vector<SequenceFrame>& frames, bool strict) {
    std::vector<int> found;
    for (const SequenceFrame& f : frames)
        if (f.frame) found.push_back(*f.frame);
    const FrameRange on_disk = FrameRange::of(std::move(found));
    const std::vector<int> missing = missing_frames(on_disk);
    if (missing.empty()) return;
    const std::string message = describe_missing_frames(on_disk, missing);
    if (strict) throw Error(text, {}, message + " (--strict)", "missing-frames");
    print_warnings({{text, {}, message + "; --frames chooses the frames", "missing-frames"}});
}

}  // namespace

Inputs resolve_inputs(const std::vector<std::string>& texts, const InputOptions& options, bool warn_of_missing) {
    Inputs inputs;
    const std::optional<FrameRange> range =
        options.frames.empty() ? std::nullopt : std::optional<FrameRange>(FrameRange::parse(options.frames));
    for (const std::string& text : texts) {
        const SequencePattern pattern = SequencePattern::for_input(text);
        inputs.any_sequence |= pattern.is_sequence();
        std::vector<SequenceFrame> frames = sequence_frames(pattern, range);
        if (warn_of_missing && pattern.is_sequence() && !range) warn_of_gaps(text, frames, options.strict);
        for (SequenceFrame& f : frames) inputs.frames.push_back(std::move(f));
    }
    return inputs;
}

BatchOptions batch_options(const InputOptions& options, const Inputs& inputs, std::string label) {
    BatchOptions batch;
    batch.threads = options.threads;
    batch.parallel_frames = options.parallel_frames;
    batch.fail_fast = options.fail_fast;
    batch.quiet = options.quiet;
    batch.verbose = options.verbose;
    batch.strict = options.strict;
    batch.label = std::move(label);
    batch.print_failures = inputs.any_sequence;
    return batch;
}

std::vector<std::filesystem::path> resolve_outputs(const std::string& output, const Inputs& inputs) {
    try {
        return output_paths(SequencePattern::parse(output), inputs.frames);
    } catch (const Error& e) {
        // A pattern that does not fit the inputs is a command line to correct, as the others.
        if (e.code() == kFrameTokenMismatch) throw UsageError(e);
        throw;
    }
}

ImageFormat check_output_option(const std::string& output, std::string_view what,
                                const OutputContent& content) {
    try {
        return check_output_format(output, what, content);
    } catch (const Error& e) {
        throw UsageError(e);
    }
}

std::string frame_label(const SequenceFrame& frame) { return frame.path.string(); }

}  // namespace cryptomatte::cli
