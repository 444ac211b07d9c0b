// cryptomatte key FILE -o OUT.exr: what the Nuke gizmo outputs, through the Keyer node.
#include "commands.h"
#include "console.h"
#include "inputs.h"
#include "node_options.h"

#include <cryptomatte/frame.h>
#include <cryptomatte/image_io.h>
#include <cryptomatte/nodes/keyer.h>

namespace cryptomatte::cli {

Command add_key_command(CLI::App& app) {
    struct Options {
        std::string file;
        std::string output;
        InputOptions input;
        std::unique_ptr<NodeOptions> node;
    };
    auto options = std::make_shared<Options>();
    CLI::App* cmd = app.add_subcommand(
        "key", "The Cryptomatte keyer: the image plus the matte, preview and so on, as the gizmo");
    cmd->add_option("FILE", options->file, "Cryptomatte EXR or sequence pattern")->required();
    cmd->add_option("-o,--output", options->output, "Output EXR or pattern")->required();
    options->node = std::make_unique<NodeOptions>(
        cmd, Keyer(), std::map<std::string, std::string>{{"layer", "-l,--layer"}, {"matte_list", "-s,--select"}});
    add_input_options(cmd, options->input);

    return {cmd, [options] {
        Keyer keyer;
        options->node->apply(keyer);
        const Inputs inputs = resolve_inputs({options->file}, options->input);
        const auto outputs = resolve_outputs(options->output, inputs);
        const auto batch = run_batch(inputs.frames, [&](FrameContext& context) {
            const CryptomatteFile file = CryptomatteFile::open(context.input.path);
            CryptomatteWriteOptions write;
            write.inputs = {file.path()};
            check_output_path(outputs[context.index], WriteOptions{write.inputs});
            FrameLoadOptions load;
            load.threads = context.threads;
            const Frame frame = load_frame(file, load);
            Warnings warnings = frame.warnings;
            keyer.selection(frame, &warnings);
            for (Warning& w : warnings) w.file = context.input.path.string();
            context.warn(warnings);
            write_frame(outputs[context.index], keyer.evaluate(frame, std::nullopt, context.threads), write);
        }, batch_options(options->input, inputs, "key"));
        return batch_exit_code(batch);
    }};
}

}  // namespace cryptomatte::cli
