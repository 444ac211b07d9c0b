// cryptomatte prune FILE -o OUT: each type's manifest keeps only the names some pixel holds; a
// sequence's frames all get the union over the sequence, so it keeps one manifest. Every
// channel, pixel and other attribute is copied unchanged.
#include "batch.h"
#include "commands.h"
#include "inputs.h"

#include <cryptomatte/rewrite.h>

#include <fmt/format.h>

#include <map>
#include <memory>
#include <mutex>

namespace cryptomatte::cli {

namespace {

struct PruneOptions {
    std::string file;
    std::string output;
    std::string layer;  // one type; default every type with a manifest
    OpenOptions open;
    InputOptions input;
};

// What one frame wrote: "OUT: CryptoObject: kept 300 of 100000 names, dropped 99700".
std::string pruned_lines(const std::filesystem::path& output, const std::vector<PrunedType>& pruned) {
    std::string text;
    for (const PrunedType& p : pruned)
        text += fmt::format("{}: {}: kept {} of {} names, dropped {}\n", output.string(), p.type, p.kept, p.names,
                            p.names - p.kept);
    return text;
}

}  // namespace

Command add_prune_command(CLI::App& app) {
    auto o = std::make_shared<PruneOptions>();
    CLI::App* cmd = app.add_subcommand(
        "prune", "Write a copy whose manifests keep only the names some pixel holds (a sequence: in any frame)");
    cmd->add_option("FILE", o->file, "Cryptomatte EXR or sequence pattern")->required();
    cmd->add_option("-o,--output", o->output, "Output EXR or pattern (one per input frame)")->required();
    cmd->add_option("-l,--layer,--type", o->layer, "The Cryptomatte type to prune (default: every type with a manifest)");
    add_open_options(cmd, o->open);
    add_input_options(cmd, o->input);
    add_skip_existing_option(cmd, o->input);

    return {cmd, [o] {
        check_output_option(o->output, "prune", OutputContent{0, true});
        const Inputs inputs = resolve_inputs({o->file}, o->input);
        const std::vector<std::filesystem::path> outputs = resolve_outputs(o->output, inputs);
        std::vector<std::filesystem::path> input_paths;
        for (const SequenceFrame& frame : inputs.frames) input_paths.push_back(frame.path);
        check_rewrite_outputs(input_paths, outputs);

        // One frame: held and written in one pass. A sequence: the union over every frame first,
        // so that every frame is written with the same manifests; a frame that fails there
        // stops the command before anything is written.
        std::mutex mutex;
        std::map<std::string, IdSet> held;
        const auto hold = [&](const CryptomatteFile& file, int threads) {
            for (const CryptomatteType* type : prunable_types(file, o->layer)) {
                IdSet ids = held_ids(file, *type, threads);
                const std::lock_guard lock(mutex);
                held[type->metadata.key].merge(ids);
            }
        };
        const auto write = [&](FrameContext& context, const CryptomatteFile& file) {
            const std::filesystem::path& output = outputs[context.index];
            context.out(pruned_lines(output, prune_frame(file, output, held, o->layer, input_paths)));
        };

        const BatchOptions options = batch_options(o->input, inputs, "prune");
        if (inputs.frames.size() == 1) {
            return batch_exit_code(run_batch(inputs.frames, [&](FrameContext& context) {
                if (skip_finished(context, o->input, {outputs[context.index]})) return;
                const CryptomatteFile file = context.open(o->open);
                context.warn(file.warnings());
                hold(file, context.threads);
                write(context, file);
            }, options));
        }
        const BatchSummary union_pass = run_batch(inputs.frames, [&](FrameContext& context) {
            const CryptomatteFile file = context.open(o->open);
            context.warn(file.warnings());
            hold(file, context.threads);
        }, options);
        if (!union_pass.ok()) return batch_exit_code(union_pass);
        return batch_exit_code(run_batch(inputs.frames, [&](FrameContext& context) {
            if (skip_finished(context, o->input, {outputs[context.index]})) return;
            write(context, context.open(o->open));
        }, options));
    }};
}

}  // namespace cryptomatte::cli
