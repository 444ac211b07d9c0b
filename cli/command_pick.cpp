// cryptomatte pick FILE X Y: every rank at one pixel.
#include "commands.h"
#include "console.h"
#include "inputs.h"
#include "json_output.h"

#include <cryptomatte/file.h>
#include <cryptomatte/pick.h>

#include <fmt/format.h>

#include <set>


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
            const CryptomatteFile file = context.open(options->open);
            context.warn(file.warnings());
            // Without -l, a file of several types reports the pixel in each, as names lists each.
            std::vector<const CryptomatteType*> types;
            std::set<std::string> names;
            for (const CryptomatteType& t : file.types()) names.insert(t.name());
            // Two keys naming one type are chosen by key (file.type lists them), never both shown alike.
            const bool every_type = options->type.empty() && file.types().size() > 1 && names.size() == file.types().size();
            if (every_type) {
                for (const CryptomatteType& t : file.types())
                    if (t.usable()) types.push_back(&t);
                    else context.warn({{file.path().string(), t.name(), fmt::format("not picked: {}", t.problem),
                                        "type-not-loaded"}});
            } else {
                types.push_back(&file.type(options->type));
            }
            std::string text;
            nlohmann::ordered_json per_type = nlohmann::ordered_json::array();
            for (const CryptomatteType* type : types) {
                context.warn(type->warnings);  // an unreadable manifest, among others
                const int y = options->nuke ? nuke_to_display_y(type->display_window, options->y) : options->y;
                const PickResult result = pick(file, *type, options->x, y);
                nlohmann::ordered_json ranks = nlohmann::ordered_json::array();
                text += fmt::format("{}: {} at ({}, {})", context.input.path.string(), type->name(), result.x, result.y);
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
                per_type.push_back({{"layer", type->name()}, {"x", result.x}, {"y", result.y},
                                    {"inside_display_window", result.inside_display_window},
                                    {"inside_data_window", result.inside_data_window}, {"ranks", ranks}});
            }
            if (!options->json) context.out(text);
            nlohmann::ordered_json json{{"file", context.input.path.string()}, {"frame", frame_json(context.input)}};
            if (!every_type) {
                for (auto& [key, value] : per_type.front().items()) json[key] = value;
            } else {
                json["layer"] = nullptr;
                json["types"] = per_type;
            }
            return json;
        }, batch_options(options->input, inputs, "pick"));

        if (options->json) print_files_json(inputs.frames, batch.results, batch.summary);
        return batch_exit_code(batch.summary);
    }};
}

}  // namespace cryptomatte::cli
