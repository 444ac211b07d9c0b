// cryptomatte key FILE -o OUT.exr: what the Nuke gizmo outputs, through the Keyer node.
#include "commands.h"
#include "console.h"
#include "node_command.h"

#include <cryptomatte/frame.h>
#include <cryptomatte/image_io.h>
#include <cryptomatte/nodes/keyer.h>
#include <cryptomatte/writer.h>

namespace cryptomatte::cli {

Command add_key_command(CLI::App& app) {
    return add_node_command<Keyer>(
        app, "key", "The Cryptomatte keyer: the image plus the matte, preview and so on, as the gizmo",
        "Output image or pattern: .exr; .png or .tif with --remove-channels",
        [](const Keyer& keyer, FrameContext& context, const std::filesystem::path& output,
           const OpenOptions& open) {
            const CryptomatteFile file = context.open(open);
            // Refused from the header, before decoding; the exact count is checked below.
            const bool keeps_cryptomatte = !keyer.parameters().get_bool("remove_channels") && !file.types().empty();
            check_output_format(output, "key", {0, keeps_cryptomatte});
            CryptomatteWriteOptions write;
            write.inputs = {file.path()};
            check_output_path(output, WriteOptions{write.inputs});
            const Frame frame = load_frame(file, {}, context.threads);
            context.warn(frame.warnings);
            Warnings selection;
            keyer.selection(frame, &selection);
            context.warn(selection);
            Frame keyed = keyer.evaluate(frame, std::nullopt, context.threads);
            std::size_t channels = keyed.image.channels.size();
            for (const LoadedType& type : keyed.cryptomattes) channels += 2 * type.ranks->rank_count();
            check_output_format(output, "key", {channels, !keyed.cryptomattes.empty()});
            write_frame(output, std::move(keyed), write, context.threads);
        });
}

}  // namespace cryptomatte::cli
