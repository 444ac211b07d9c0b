// A command that evaluates one node per frame, `NAME FILE -o OUT`: the node's parameters as
// flags (layer as -l/--layer, matte_list as -s/--select), the sequence options, and one output
// per frame. What a frame does is the command's own: `run_frame(node, context, output, open)`,
// `open` the --allow-half and --no-manifest options to open the frame's file with.
#pragma once

#include "batch.h"
#include "commands.h"
#include "inputs.h"
#include "node_options.h"

#include <filesystem>
#include <map>
#include <memory>
#include <string>

namespace cryptomatte::cli {

template <typename NodeType, typename RunFrame>
Command add_node_command(CLI::App& app, const std::string& name, const std::string& help,
                         const std::string& output_help, RunFrame run_frame) {
    struct Options {
        std::string file;
        std::string output;
        OpenOptions open;
        InputOptions input;
        std::unique_ptr<NodeOptions> node;
    };
    auto options = std::make_shared<Options>();
    CLI::App* cmd = app.add_subcommand(name, help);
    cmd->add_option("FILE", options->file, "Cryptomatte EXR or sequence pattern")->required();
    cmd->add_option("-o,--output", options->output, output_help)->required();
    options->node = std::make_unique<NodeOptions>(
        cmd, NodeType(), std::map<std::string, std::string>{{"layer", "-l,--layer,--type"}, {"matte_list", "-s,--select"}});
    add_open_options(cmd, options->open);
    add_input_options(cmd, options->input);
    add_skip_existing_option(cmd, options->input);

    return {cmd, [options, name, run_frame] {
        check_output_option(options->output, name);  // the extension; the content per frame
        NodeType node;
        options->node->apply(node);
        const Inputs inputs = resolve_inputs({options->file}, options->input);
        const std::vector<std::filesystem::path> outputs = resolve_outputs(options->output, inputs);
        const BatchSummary batch = run_batch(inputs.frames, [&](FrameContext& context) {
            if (skip_finished(context, options->input, {outputs[context.index]})) return;
            run_frame(node, context, outputs[context.index], options->open);
        }, batch_options(options->input, inputs, name));
        return batch_exit_code(batch);
    }};
}

}  // namespace cryptomatte::cli
