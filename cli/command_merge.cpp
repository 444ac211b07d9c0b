// cryptomatte merge A B... -o OUT: renders of one shot joined into one Cryptomatte file, objects
// split between them (--mode objects) or parts of the frame (--mode tiles), in the form repack
// writes; the beauty and other channels from --beauty (default: the first input).
#include "batch.h"
#include "commands.h"
#include "console.h"
#include "inputs.h"
#include "rank_report.h"

#include <cryptomatte/merge.h>
#include <cryptomatte/rewrite.h>
#include <cryptomatte/sequence.h>

#include <fmt/format.h>

#include <memory>

namespace cryptomatte::cli {

namespace {

struct MergeCliOptions {
    std::vector<std::string> files;
    std::string output;
    std::string mode = "objects";
    std::string beauty;
    std::string preview = "drop";
    MergeOptions merge;
    OpenOptions open;
    InputOptions input;
};

// Each frame's inputs: a sequence among them gives the frames (--frames, or those on disk of the
// first sequence), and every input (and the beauty) is that frame of its own pattern.
struct Frames {
    Inputs inputs;  // the first input's frames, which the batch runs over
    std::vector<SequencePattern> patterns;
    std::optional<SequencePattern> beauty;
};

Frames resolve_frames(const MergeCliOptions& o) {
    Frames f;
    const SequencePattern* first_sequence = nullptr;
    for (const std::string& text : o.files) f.patterns.push_back(SequencePattern::for_input(text));
    if (!o.beauty.empty()) f.beauty = SequencePattern::for_input(o.beauty);
    for (const SequencePattern& p : f.patterns)
        if (p.is_sequence() && !first_sequence) first_sequence = &p;
    f.inputs.any_sequence = first_sequence != nullptr;
    if (!first_sequence) {
        if (!o.input.frames.empty()) throw UsageError("--frames needs a sequence pattern among the inputs");
        if (f.beauty && f.beauty->is_sequence())
            throw UsageError("--beauty is a sequence pattern, and no input is: give the inputs as patterns too");
        f.inputs.frames.push_back({std::nullopt, f.patterns.front().path_for(0)});
        return f;
    }
    const FrameRange range =
        o.input.frames.empty() ? discover_frames(*first_sequence) : FrameRange::parse(o.input.frames);
    for (int frame : range.frames()) f.inputs.frames.push_back({frame, f.patterns.front().path_for(frame)});
    return f;
}

}  // namespace

Command add_merge_command(CLI::App& app) {
    auto o = std::make_shared<MergeCliOptions>();
    CLI::App* cmd = app.add_subcommand(
        "merge", "Join renders of one shot (objects split between them, or tiles of the frame) into one file");
    cmd->add_option("FILES", o->files, "Two or more Cryptomatte EXRs or sequence patterns")->required()->expected(2, -1);
    cmd->add_option("-o,--output", o->output, "Output EXR or pattern (one per frame)")->required();
    cmd->add_option("--mode", o->mode,
                    "objects: renders whose objects were split (holdouts); tiles: renders of parts of the frame")
        ->check(CLI::IsMember({"objects", "tiles"}));
    cmd->add_option("--beauty", o->beauty, "The EXR (or pattern) the beauty and other channels come from (default: the first input)");
    cmd->add_option("-l,--layer,--type", o->merge.type, "The Cryptomatte type to merge (default: every type)");
    cmd->add_option("--ranks", o->merge.ranks, "Ranks to write per type (default: the most any input holds)")
        ->check(CLI::PositiveNumber);
    cmd->add_flag("--sidecar", o->merge.sidecar_manifests,
                  "Write each manifest as a sidecar <output stem>.<type>.json, named by manif_file");
    cmd->add_option("--preview", o->preview, "The preview layer <type>.RGB: drop, or make (the gizmo's palette)")
        ->check(CLI::IsMember({"drop", "make"}));
    cmd->add_option("--compression", o->merge.compression,
                    "EXR output compression: none, rle, zips, zip or piz (default: the beauty's when lossless, else zip)");
    add_open_options(cmd, o->open);
    add_input_options(cmd, o->input);
    add_skip_existing_option(cmd, o->input);

    return {cmd, [o] {
        check_output_option(o->output, "merge", OutputContent{0, true});
        o->merge.mode = *parse_merge_mode(o->mode);
        o->merge.preview = *parse_preview_choice(o->preview);
        if (!o->merge.compression.empty()) check_lossless_compression(o->merge.compression, o->output);
        const Frames frames = resolve_frames(*o);
        const Inputs& inputs = frames.inputs;
        const std::vector<std::filesystem::path> outputs = resolve_outputs(o->output, inputs);
        std::vector<std::filesystem::path> firsts;
        for (const SequenceFrame& frame : inputs.frames) firsts.push_back(frame.path);
        check_rewrite_outputs(firsts, outputs, "merge");
        for (const SequenceFrame& frame : inputs.frames) {
            for (const SequencePattern& p : frames.patterns) o->merge.protected_paths.push_back(p.path_for(frame.frame.value_or(0)));
            if (frames.beauty) o->merge.protected_paths.push_back(frames.beauty->path_for(frame.frame.value_or(0)));
        }

        // Opens one frame's inputs on the frame's threads; the first is the batch's own frame.
        const auto open_all = [&](FrameContext& context) {
            std::vector<CryptomatteFile> files;
            OpenOptions open = o->open;
            open.threads = context.threads;
            for (const SequencePattern& p : frames.patterns)
                files.push_back(CryptomatteFile::open(p.path_for(context.input.frame.value_or(0)), open));
            return files;
        };
        const auto beauty_of = [&](const FrameContext& context) {
            const int frame = context.input.frame.value_or(0);
            return frames.beauty ? frames.beauty->path_for(frame) : frames.patterns.front().path_for(frame);
        };
        const auto pointers = [](const std::vector<CryptomatteFile>& files) {
            std::vector<const CryptomatteFile*> out;
            for (const CryptomatteFile& f : files) out.push_back(&f);
            return out;
        };

        const BatchOptions options = batch_options(o->input, inputs, "merge");
        // A sequence is checked whole first: a frame merge would refuse stops the command before
        // anything is written.
        if (inputs.frames.size() > 1) {
            const BatchSummary checked = run_batch(inputs.frames, [&](FrameContext& context) {
                const std::vector<CryptomatteFile> files = open_all(context);
                check_merge(pointers(files), beauty_of(context), outputs[context.index], o->merge);
            }, options);
            if (!checked.ok()) return batch_exit_code(checked);
        }
        return batch_exit_code(run_batch(inputs.frames, [&](FrameContext& context) {
            const std::filesystem::path& output = outputs[context.index];
            if (skip_finished(context, o->input, {output})) return;
            const std::vector<CryptomatteFile> files = open_all(context);
            for (const CryptomatteFile& f : files) context.warn(f.warnings());
            const MergeResult result = merge(pointers(files), beauty_of(context), output, o->merge, context.threads);
            context.warn(result.warnings);
            std::string text;
            for (const MergedType& t : result.types)
                text += fmt::format("{}: {}: joined from {} input{}, {}\n", output.string(), t.type, t.inputs,
                                    t.inputs == 1 ? "" : "s", rank_report(t.figures, false));
            context.out(text);
        }, options));
    }};
}

}  // namespace cryptomatte::cli
