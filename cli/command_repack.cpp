// cryptomatte repack FILE -o OUT: the file rewritten in the form every host reads (one part,
// float ranks <Type>NN.RGBA sorted in every pixel, the manifest embedded or a sidecar), every
// other channel and attribute copied unchanged.
#include "batch.h"
#include "commands.h"
#include "inputs.h"
#include "rank_report.h"

#include <cryptomatte/image_io.h>
#include <cryptomatte/repack.h>
#include <cryptomatte/rewrite.h>

#include <fmt/format.h>

#include <memory>

namespace cryptomatte::cli {

namespace {

struct RepackCliOptions {
    std::string file;
    std::string output;
    std::string preview = "keep";
    RepackOptions repack;
    OpenOptions open;
    InputOptions input;
};

// What one frame wrote, a line a type:
// "OUT: CryptoObject: 6 ranks, 1234 pixels reordered, manifest embedded (250 names)".
std::string repacked_lines(const std::filesystem::path& output, const RepackResult& result) {
    std::string text;
    for (const RepackedType& t : result.types) {
        text += fmt::format("{}: {}", output.string(), t.type);
        if (t.name != t.type) text += fmt::format(" as {}", t.name);
        text += ": " + rank_report(t, true) + "\n";
    }
    return text;
}

}  // namespace

Command add_repack_command(CLI::App& app) {
    auto o = std::make_shared<RepackCliOptions>();
    CLI::App* cmd = app.add_subcommand(
        "repack", "Rewrite a file in the form every host reads: one part, sorted float ranks, the manifest embedded");
    cmd->add_option("FILE", o->file, "Cryptomatte EXR or sequence pattern")->required();
    cmd->add_option("-o,--output", o->output, "Output EXR or pattern (one per input frame)")->required();
    cmd->add_option("-l,--layer,--type", o->repack.type,
                    "The Cryptomatte type to repack; the others are copied unchanged (default: every type)");
    cmd->add_flag("--sidecar", o->repack.sidecar_manifests,
                  "Write each manifest as a sidecar <output stem>.<type>.json, named by manif_file");
    cmd->add_option("--preview", o->preview, "The preview layer <type>.RGB: keep, drop or make (the gizmo's palette)")
        ->check(CLI::IsMember({"keep", "drop", "make"}));
    cmd->add_flag("--nuke-names", o->repack.nuke_names,
                  "Type names as Nuke keeps them: letters, digits and _, others replaced by _");
    cmd->add_option("--ranks", o->repack.ranks, "Keep the top N ranks of each type and report the coverage dropped")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--compression", o->repack.compression,
                    "EXR output compression: none, rle, zips, zip or piz (default: the input's when lossless, else zip)");
    add_open_options(cmd, o->open);
    add_input_options(cmd, o->input);
    add_skip_existing_option(cmd, o->input);

    return {cmd, [o] {
        check_output_option(o->output, "repack", OutputContent{0, true});
        o->repack.preview = *parse_preview_choice(o->preview);
        if (!o->repack.compression.empty()) check_lossless_compression(o->repack.compression, o->output);
        const Inputs inputs = resolve_inputs({o->file}, o->input);
        const std::vector<std::filesystem::path> outputs = resolve_outputs(o->output, inputs);
        for (const SequenceFrame& frame : inputs.frames) o->repack.inputs.push_back(frame.path);
        check_rewrite_outputs(o->repack.inputs, outputs, "repack");

        const BatchOptions options = batch_options(o->input, inputs, "repack");
        // A sequence is checked whole first: a frame repack would refuse stops the command
        // before anything is written.
        if (inputs.frames.size() > 1) {
            const BatchSummary checked = run_batch(inputs.frames, [&](FrameContext& context) {
                check_repack(context.open(o->open), outputs[context.index], o->repack);
            }, options);
            if (!checked.ok()) return batch_exit_code(checked);
        }
        return batch_exit_code(run_batch(inputs.frames, [&](FrameContext& context) {
            const std::filesystem::path& output = outputs[context.index];
            if (skip_finished(context, o->input, {output})) return;
            const CryptomatteFile file = context.open(o->open);
            context.warn(file.warnings());
            const RepackResult result = repack(file, output, o->repack, context.threads);
            context.warn(result.warnings);
            context.out(repacked_lines(output, result));
        }, options));
    }};
}

}  // namespace cryptomatte::cli
