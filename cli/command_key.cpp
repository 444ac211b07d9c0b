// cryptomatte key FILE -o OUT.exr: what the Nuke gizmo outputs, through the Keyer node.
#include "commands.h"
#include "console.h"
#include "node_command.h"

#include <cryptomatte/frame.h>
#include <cryptomatte/image_io.h>
#include <cryptomatte/nodes/keyer.h>

namespace cryptomatte::cli {

Command add_key_command(CLI::App& app) {
    return add_node_command<Keyer>(
        app, "key", "The Cryptomatte keyer: the image plus the matte, preview and so on, as the gizmo",
        "Output EXR or pattern",
        [](const Keyer& keyer, FrameContext& context, const std::filesystem::path& output,
           const OpenOptions& open) {
            const CryptomatteFile file = CryptomatteFile::open(context.input.path, open);
            CryptomatteWriteOptions write;
            write.inputs = {file.path()};
            check_output_path(output, WriteOptions{write.inputs});
            FrameLoadOptions load;
            load.threads = context.threads;
            const Frame frame = load_frame(file, load);
            Warnings warnings = frame.warnings;
            keyer.selection(frame, &warnings);
            for (Warning& w : warnings) w.file = context.input.path.string();
            context.warn(warnings);
            write_frame(output, keyer.evaluate(frame, std::nullopt, context.threads), write);
        });
}

}  // namespace cryptomatte::cli
