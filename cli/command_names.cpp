// cryptomatte names FILE [PATTERN...]: the manifest names a selection matches, with IDs.
#include "commands.h"
#include "console.h"
#include "inputs.h"
#include "json_output.h"

#include <cryptomatte/file.h>
#include <cryptomatte/matte_list.h>

#include <fmt/format.h>


namespace cryptomatte::cli {

Command add_names_command(CLI::App& app) {
    struct Options {
        std::string file;
        std::string layer;
        std::vector<std::string> patterns;
        bool count = false;
        bool json = false;
        InputOptions input;
    };
    auto options = std::make_shared<Options>();
    CLI::App* cmd = app.add_subcommand("names", "List the manifest names a selection matches");
    cmd->add_option("FILE", options->file, "Cryptomatte EXR or sequence pattern")->required();
    cmd->add_option("PATTERN", options->patterns,
                    "Matte lists (names, wildcards, -exclusions); default: every name");
    cmd->add_option("-l,--layer", options->layer, "Cryptomatte type");
    cmd->add_flag("--count", options->count, "Print only how many names match");
    cmd->add_flag("--json", options->json, "Print JSON (schema in docs/cli.md)");
    add_input_options(cmd, options->input);

    return {cmd, [options] {
        // One list of all patterns; re-resolved per frame, since names change over a shot.
        std::vector<MatteEntry> entries;
        for (const std::string& text : options->patterns) {
            const MatteList list = MatteList::parse(text);
            entries.insert(entries.end(), list.entries().begin(), list.entries().end());
        }
        if (entries.empty()) entries.push_back(MatteEntry::pattern("*"));
        const MatteList selection(entries);

        const Inputs inputs = resolve_inputs({options->file}, options->input);
        auto batch = run_batch(inputs.frames, [&](FrameContext& context) {
            const CryptomatteFile file = CryptomatteFile::open(context.input.path);
            const CryptomatteType& type = file.type(options->layer);
            const IdSet ids = selection.resolve(type.manifest.get());
            std::vector<const ManifestEntry*> matched;
            for (const ManifestEntry& e : type.manifest->entries())
                if (ids.count(e.id)) matched.push_back(&e);

            nlohmann::ordered_json json = {{"file", context.input.path.string()},
                                           {"frame", frame_json(context.input)},
                                           {"layer", type.name()}, {"count", matched.size()}};
            if (options->json) {
                nlohmann::ordered_json names = nlohmann::ordered_json::array();
                if (!options->count)
                    for (const ManifestEntry* e : matched)
                        names.push_back({{"name", e->name}, {"hex", id_to_hex(e->id)},
                                         {"id", static_cast<double>(id_to_float(e->id))}});
                json["names"] = names;
            } else if (options->count) {
                context.out(inputs.any_sequence ? fmt::format("{} {}\n", context.input.path.string(), matched.size())
                                                : fmt::format("{}\n", matched.size()));
            } else {
                std::string text;
                for (const ManifestEntry* e : matched) text += fmt::format("{}  {}\n", id_to_hex(e->id), e->name);
                context.out(text);
            }
            return json;
        }, batch_options(options->input, inputs, "names"));

        if (options->json) print_files_json(inputs.frames, batch.results, batch.summary);
        return batch_exit_code(batch.summary);
    }};
}

}  // namespace cryptomatte::cli
