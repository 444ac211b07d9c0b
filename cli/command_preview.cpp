// cryptomatte preview FILE -o OUT: the keyable colour image, through the Preview node.
#include "commands.h"
#include "console.h"
#include "inputs.h"
#include "node_options.h"

#include <cryptomatte/frame.h>
#include <cryptomatte/image_io.h>
#include <cryptomatte/nodes/preview.h>

namespace cryptomatte::cli {

Command add_preview_command(CLI::App& app) {
    struct Options {
        std::string file;
        std::string output;
        InputOptions input;
        std::unique_ptr<NodeOptions> node;
    };
    auto options = std::make_shared<Options>();
    CLI::App* cmd = app.add_subcommand("preview", "Write the keyable colour image (Nuke palette)");
    cmd->add_option("FILE", options->file, "Cryptomatte EXR or sequence pattern")->required();
    cmd->add_option("-o,--output", options->output, "Output image or pattern (.png, .exr, ...)")->required();
    options->node = std::make_unique<NodeOptions>(
        cmd, PreviewNode(), std::map<std::string, std::string>{{"layer", "-l,--layer"}, {"matte_list", "-s,--select"}});
    add_input_options(cmd, options->input);

    return {cmd, [options] {
        PreviewNode node;
        options->node->apply(node);
        const Inputs inputs = resolve_inputs({options->file}, options->input);
        const auto outputs = resolve_outputs(options->output, inputs);
        const auto batch = run_batch(inputs.frames, [&](FrameContext& context) {
            const CryptomatteFile file = CryptomatteFile::open(context.input.path);
            WriteOptions write;
            write.inputs = {file.path()};
            check_output_path(outputs[context.index], write);
            FrameLoadOptions load;
            load.image_channels = false;
            load.types = {file.type(node.parameters().get_string("layer")).name()};
            load.threads = context.threads;
            const Frame frame = load_frame(file, load);
            write_image(outputs[context.index], node.evaluate(frame, std::nullopt, context.threads).image, write);
        }, batch_options(options->input, inputs, "preview"));
        return batch_exit_code(batch);
    }};
}

}  // namespace cryptomatte::cli
