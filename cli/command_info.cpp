// cryptomatte info FILE...: every type in every part, for people or (--json) pipelines.
#include "commands.h"
#include "console.h"
#include "inputs.h"
#include "json_output.h"

#include <cryptomatte/file.h>

#include <cryptomatte/lint.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>


namespace cryptomatte::cli {

namespace {

using nlohmann::ordered_json;

ordered_json incomplete_json(const CryptomatteFile& file) {
    ordered_json list = ordered_json::array();
    for (const IncompletePart& p : file.incomplete_parts())
        list.push_back({{"part", p.part}, {"missing_chunks", p.missing_chunks}, {"chunks", p.chunks}});
    return list;
}

// Every problem of a file with a machine-readable code, as lint's findings are.
ordered_json diagnostics_json(const CryptomatteFile& file) {
    ordered_json list = ordered_json::array();
    // The key "layer" holds the type's name: kept for the scripts that read it (docs/cli.md).
    const auto add = [&](const char* severity, const std::string& code, const std::string& type,
                         const std::string& message) {
        list.push_back({{"severity", severity}, {"code", code}, {"layer", type}, {"message", message}});
    };
    for (const IncompletePart& p : file.incomplete_parts()) add("error", "incomplete", "", incomplete_part_message(p));
    for (const Warning& w : file.warnings()) add("warning", w.code.empty() ? "warning" : w.code, w.type, w.message);
    for (const CryptomatteType& t : file.types()) {
        for (const Warning& w : t.warnings) add("warning", w.code.empty() ? "warning" : w.code, t.name(), w.message);
        if (!t.usable()) add("error", type_problem_code(t.problem_kind), t.name(), t.problem);
    }
    return list;
}

ordered_json warnings_json(const Warnings& warnings) {
    ordered_json list = ordered_json::array();
    for (const Warning& w : warnings) list.push_back(w.message);
    return list;
}

ordered_json type_json(const CryptomatteType& type) {
    ordered_json ranks = ordered_json::array();
    for (std::size_t r = 0; r < type.layout.ranks.size(); ++r) {
        const Rank& rank = type.layout.ranks[r];
        ranks.push_back({{"rank", r}, {"part", rank.id.part}, {"id", rank.id.name},
                         {"coverage", rank.coverage.name}, {"type", to_string(rank.id.type)}});
    }
    ordered_json preview = ordered_json::array();
    for (const ChannelRef& c : type.layout.preview) preview.push_back(c.name);
    ordered_json collisions = ordered_json::array();
    for (const Collision& c : type.manifest->collisions())
        collisions.push_back({{"id", id_to_hex(c.id)}, {"names", c.names}});

    ordered_json manifest = {{"source", to_string(type.manifest_source)},
                             {"names", type.manifest->size()}};
    manifest["path"] = type.manifest_source == ManifestSource::Sidecar
                           ? ordered_json(type.sidecar_path.string())
                           : ordered_json(nullptr);
    ordered_json out = {
        {"name", type.name()},
        {"key", type.metadata.key},
        {"hash", type.metadata.hash},
        {"conversion", type.metadata.conversion},
        {"rank_count", type.rank_count()},
        {"layers", type.layout.rank_layers},
        {"ranks", ranks},
        {"preview_channels", preview},
        {"compression", type.compression},
        {"data_window", box_json(type.data_window)},
        {"display_window", box_json(type.display_window)},
        {"manifest", manifest},
        {"collisions", collisions},
        {"warnings", warnings_json(type.warnings)},
    };
    out["problem"] = type.usable() ? ordered_json(nullptr) : ordered_json(type.problem);
    return out;
}

std::string box_text(const Box& b) {
    return fmt::format("({}, {}) - ({}, {}), {}x{}", b.xmin, b.ymin, b.xmax, b.ymax, b.width(),
                       b.height());
}

std::string type_text(const CryptomatteType& type) {
    std::string text;
    auto out = std::back_inserter(text);
    fmt::format_to(out, "  type {} (key {})\n", type.name(), type.metadata.key);
    fmt::format_to(out, "    hash: {}, conversion: {}\n", type.metadata.hash, type.metadata.conversion);
    if (!type.layout.ranks.empty()) {
        fmt::format_to(out, "    ranks: {} in layers {}\n", type.rank_count(), fmt::join(type.layout.rank_layers, ", "));
        std::vector<std::string> channels;
        for (const Rank& rank : type.layout.ranks) {
            channels.push_back(rank.id.name);
            channels.push_back(rank.coverage.name);
        }
        fmt::format_to(out, "    channels: {} ({})\n", fmt::join(channels, ", "),
                   to_string(type.layout.ranks.front().id.type));
        fmt::format_to(out, "    compression: {}\n", type.compression);
        fmt::format_to(out, "    data window: {}\n", box_text(type.data_window));
        fmt::format_to(out, "    display window: {}\n", box_text(type.display_window));
    }
    if (!type.layout.preview.empty()) {
        std::vector<std::string> names;
        for (const ChannelRef& c : type.layout.preview) names.push_back(c.name);
        fmt::format_to(out, "    preview channels: {} (not ranks)\n", fmt::join(names, ", "));
    }
    if (type.manifest_source == ManifestSource::Sidecar)
        fmt::format_to(out, "    manifest: sidecar {}, {} names\n", type.sidecar_path.string(), type.manifest->size());
    else
        fmt::format_to(out, "    manifest: {}, {} names\n", to_string(type.manifest_source), type.manifest->size());
    const auto collisions = type.manifest->collisions();
    if (collisions.empty()) fmt::format_to(out, "    collisions: none\n");
    for (const Collision& c : collisions)
        fmt::format_to(out, "    collision: {} is shared by {}\n", id_to_hex(c.id), fmt::join(c.names, ", "));
    for (const Warning& w : type.warnings) fmt::format_to(out, "    warning: {}\n", w.message);
    if (!type.usable()) fmt::format_to(out, "    error: {}\n", type.problem);
    return text;
}

}  // namespace

Command add_info_command(CLI::App& app) {
    struct Options {
        std::vector<std::string> files;
        bool json = false;
        OpenOptions open;
        InputOptions input;
    };
    auto options = std::make_shared<Options>();
    CLI::App* cmd = app.add_subcommand("info", "Describe every Cryptomatte type in each file");
    cmd->add_option("FILE", options->files, "Cryptomatte EXRs or sequence patterns")->required();
    cmd->add_flag("--json", options->json, "Print JSON (schema in docs/cli.md)");
    add_open_options(cmd, options->open);
    add_input_options(cmd, options->input);

    return {cmd, [options] {
        const Inputs inputs = resolve_inputs(options->files, options->input);
        const OpenOptions& open = options->open;
        struct FileInfo {
            ordered_json json;
            bool problem = false;
        };
        auto batch = run_batch(inputs.frames, [&](FrameContext& context) {
            const CryptomatteFile file = context.open(open);
            FileInfo info;
            for (const CryptomatteType& t : file.types()) info.problem |= !t.usable();
            info.problem |= !file.incomplete_parts().empty();
            // Problems also on stderr, in the one-line forms, so a script sees them without parsing.
            const std::string path = context.input.path.string();
            const auto located = [&](Warnings list, const std::string& type) {
                for (Warning& w : list) {
                    if (w.file.empty()) w.file = path;
                    if (w.type.empty()) w.type = type;
                }
                return list;
            };
            context.warn(located(file.warnings(), {}));
            for (const CryptomatteType& t : file.types()) context.warn(located(t.warnings, t.name()));
            for (const IncompletePart& part : file.incomplete_parts())
                context.err(fmt::format("cryptomatte: error: {}: {}\n", path, incomplete_part_message(part)));
            for (const CryptomatteType& t : file.types())
                if (!t.usable()) context.err(fmt::format("cryptomatte: error: {}\n", join_location(path, t.name(), t.problem)));
            if (options->json) {
                ordered_json types = ordered_json::array();
                for (const CryptomatteType& t : file.types()) types.push_back(type_json(t));
                info.json = {{"file", context.input.path.string()}, {"frame", frame_json(context.input)},
                             {"parts", file.part_count()}, {"warnings", warnings_json(file.warnings())},
                             {"incomplete_parts", incomplete_json(file)}, {"diagnostics", diagnostics_json(file)},
                             {"types", types}};
                return info;
            }
            std::string text = fmt::format("{}: {} part{}, {} Cryptomatte type{}\n",
                                           context.input.path.string(), file.part_count(),
                                           file.part_count() == 1 ? "" : "s", file.types().size(),
                                           file.types().size() == 1 ? "" : "s");
            for (const Warning& w : file.warnings()) text += fmt::format("  warning: {}\n", w.message);
            for (const IncompletePart& part : file.incomplete_parts())
                text += fmt::format("  error: {}\n", incomplete_part_message(part));
            for (const CryptomatteType& t : file.types()) text += type_text(t);
            context.out(text);
            return info;
        }, batch_options(options->input, inputs, "info"));

        bool problem = false;
        std::vector<std::optional<ordered_json>> results;
        for (const auto& info : batch.results) {
            problem |= info && info->problem;
            results.push_back(info ? std::optional<ordered_json>(info->json) : std::nullopt);
        }
        if (options->json) print_files_json(inputs.frames, results, batch.summary);
        return problem ? static_cast<int>(kFailure) : batch_exit_code(batch.summary);
    }};
}

}  // namespace cryptomatte::cli
