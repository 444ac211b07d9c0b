// cryptomatte preview FILE -o OUT: the keyable colour image, through the Preview node.
#include "commands.h"
#include "console.h"
#include "node_command.h"

#include <cryptomatte/frame.h>
#include <cryptomatte/image_io.h>
#include <cryptomatte/nodes/preview_node.h>

namespace cryptomatte::cli {

Command add_preview_command(CLI::App& app) {
    return add_node_command<PreviewNode>(
        app, "preview", "Write the keyable colour image (Nuke palette)", "Output image or pattern (.png, .exr, ...)",
        [](const PreviewNode& node, FrameContext& context, const std::filesystem::path& output,
           const OpenOptions& open) {
            const CryptomatteFile file = context.open(open);
            WriteOptions write;
            write.inputs = {file.path()};
            check_output_path(output, write);
            FrameLoadOptions load;
            load.image_channels = false;
            load.types = {file.type(node.parameters().get_string("layer")).name()};
            const Frame frame = load_frame(file, load, context.threads);
            context.warn(frame.warnings);
            Warnings selection;
            node.selection(frame, &selection);
            context.warn(selection);
            write_image(output, node.evaluate(frame, std::nullopt, context.threads).image, write, context.threads);
        });
}

}  // namespace cryptomatte::cli
