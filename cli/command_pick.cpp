// cryptomatte pick FILE X Y: every rank at one pixel.
#include "commands.h"
#include "console.h"
#include "inputs.h"
#include "json_output.h"

#include <cryptomatte/file.h>
#include <cryptomatte/pick.h>

#include <fmt/format.h>


namespace cryptomatte::cli {

Command add_pick_command(CLI::App& app) {
    struct Options {
        std::string file;
        int x = 0;
        int y = 0;
        std::string type;  // -l, --layer, --type
        bool nuke = false;
        bool json = false;
        OpenOptions open;
        InputOptions input;
    };
    auto options = std::make_shared<Options>();
    CLI::App* cmd = app.add_subcommand("pick", "Every rank at a pixel: ID, name and coverage");
    cmd->add_option("FILE", options->file, "Cryptomatte EXR or sequence pattern")->required();
    cmd->add_option("X", options->x, "Column, display window")->required();
    cmd->add_option("Y", options->y, "Row, display window, counted from the top")->required();
    cmd->add_option("-l,--layer,--type", options->type, "Cryptomatte type");
    cmd->add_flag("--nuke", options->nuke, "Y counts from the bottom, as in Nuke");
    cmd->add_flag("--json", options->json, "Print JSON (schema in docs/cli.md)");
    add_open_options(cmd, options->open);
    add_input_options(cmd, options->input);

    return {cmd, [options] {
        const Inputs inputs = resolve_inputs({options->file}, options->input);
        auto batch = run_batch(inputs.frames, [&](FrameContext& context) {
            const CryptomatteFile file = CryptomatteFile::open(context.input.path, options->open);
            const CryptomatteType& type = file.type(options->type);
            context.warn(file.warnings());
            context.warn(type.warnings);  // an unreadable manifest, among others
            const int y = options->nuke ? nuke_to_display_y(type.display_window, options->y) : options->y;
            const PickResult result = pick(file, type, options->x, y);

            nlohmann::ordered_json ranks = nlohmann::ordered_json::array();
            std::string text = fmt::format("{}: {} at ({}, {})", context.input.path.string(), type.name(),
                                           result.x, result.y);
            if (!result.inside_display_window) text += ": outside the display window";
            else if (!result.inside_data_window) text += ": outside the data window (nothing stored)";
            text += "\n";
            for (const RankSample& s : result.ranks) {
                const std::string names = s.id == kBackgroundId ? "(background)"
                                          : s.names.empty()     ? "(not in the manifest)"
                                                                : fmt::format("{}", fmt::join(s.names, " | "));
                text += fmt::format("  rank {:2}  {}  {:<18}  {:.6f}  {}\n", s.rank, id_to_hex(s.id),
                                    format_float_id(s.id), s.coverage, names);
                ranks.push_back({{"rank", s.rank}, {"hex", id_to_hex(s.id)},
                                 {"id", static_cast<double>(id_to_float(s.id))}, {"coverage", s.coverage},
                                 {"names", s.names}});
            }
            if (!options->json) context.out(text);
            return nlohmann::ordered_json{
                {"file", context.input.path.string()}, {"frame", frame_json(context.input)},
                {"layer", type.name()}, {"x", result.x}, {"y", result.y},
                {"inside_display_window", result.inside_display_window},
                {"inside_data_window", result.inside_data_window}, {"ranks", ranks}};
        }, batch_options(options->input, inputs, "pick"));

        if (options->json) print_files_json(inputs.frames, batch.results, batch.summary);
        return batch_exit_code(batch.summary);
    }};
}

}  // namespace cryptomatte::cli
