// cryptomatte info FILE...: every type in every part, for people or (--json) pipelines.
#include "commands.h"
#include "console.h"

#include <cryptomatte/file.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <iostream>

namespace cryptomatte::cli {

namespace {

using nlohmann::ordered_json;

ordered_json box_json(const Box& b) { return {b.xmin, b.ymin, b.xmax, b.ymax}; }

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
        {"layers", type.layout.layers},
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

void print_type(const CryptomatteType& type) {
    fmt::print("  type {} (key {})\n", type.name(), type.metadata.key);
    fmt::print("    hash: {}, conversion: {}\n", type.metadata.hash, type.metadata.conversion);
    if (!type.layout.ranks.empty()) {
        fmt::print("    ranks: {} in layers {}\n", type.rank_count(), fmt::join(type.layout.layers, ", "));
        std::vector<std::string> channels;
        for (const Rank& rank : type.layout.ranks) {
            channels.push_back(rank.id.name);
            channels.push_back(rank.coverage.name);
        }
        fmt::print("    channels: {} ({})\n", fmt::join(channels, ", "),
                   to_string(type.layout.ranks.front().id.type));
        fmt::print("    compression: {}\n", type.compression);
        fmt::print("    data window: {}\n", box_text(type.data_window));
        fmt::print("    display window: {}\n", box_text(type.display_window));
    }
    if (!type.layout.preview.empty()) {
        std::vector<std::string> names;
        for (const ChannelRef& c : type.layout.preview) names.push_back(c.name);
        fmt::print("    preview channels: {} (not ranks)\n", fmt::join(names, ", "));
    }
    if (type.manifest_source == ManifestSource::Sidecar)
        fmt::print("    manifest: sidecar {}, {} names\n", type.sidecar_path.string(), type.manifest->size());
    else
        fmt::print("    manifest: {}, {} names\n", to_string(type.manifest_source), type.manifest->size());
    const auto collisions = type.manifest->collisions();
    if (collisions.empty()) fmt::print("    collisions: none\n");
    for (const Collision& c : collisions)
        fmt::print("    collision: {} is shared by {}\n", id_to_hex(c.id), fmt::join(c.names, ", "));
    for (const Warning& w : type.warnings) fmt::print("    warning: {}\n", w.message);
    if (!type.usable()) fmt::print("    error: {}\n", type.problem);
}

}  // namespace

Command add_info_command(CLI::App& app) {
    struct Options {
        std::vector<std::string> files;
        bool json = false;
        bool allow_half = false;
    };
    auto options = std::make_shared<Options>();
    CLI::App* cmd = app.add_subcommand("info", "Describe every Cryptomatte type in each file");
    cmd->add_option("FILE", options->files, "Cryptomatte EXR files")->required();
    cmd->add_flag("--json", options->json, "Print JSON (schema in docs/cli.md)");
    cmd->add_flag("--allow-half", options->allow_half, "Accept half-float rank channels");

    return {cmd, [options] {
        int status = kSuccess;
        ordered_json files = ordered_json::array();
        for (const std::string& path : options->files) {
            try {
                OpenOptions open;
                open.allow_half_ranks = options->allow_half;
                const CryptomatteFile file = CryptomatteFile::open(path, open);
                bool any_problem = false;
                for (const CryptomatteType& t : file.types()) any_problem |= !t.usable();
                if (any_problem) status = kFailure;
                if (options->json) {
                    ordered_json types = ordered_json::array();
                    for (const CryptomatteType& t : file.types()) types.push_back(type_json(t));
                    files.push_back({{"file", path}, {"parts", file.part_count()},
                                     {"warnings", warnings_json(file.warnings())},
                                     {"types", types}});
                    continue;
                }
                fmt::print("{}: {} part{}, {} Cryptomatte type{}\n", path, file.part_count(),
                           file.part_count() == 1 ? "" : "s", file.types().size(),
                           file.types().size() == 1 ? "" : "s");
                for (const Warning& w : file.warnings()) fmt::print("  warning: {}\n", w.message);
                for (const CryptomatteType& t : file.types()) print_type(t);
            } catch (const Error& e) {
                print_error(e);
                status = kFailure;
                if (options->json) files.push_back({{"file", path}, {"error", e.reason()}});
            }
        }
        if (options->json) std::cout << ordered_json{{"files", files}}.dump(2) << '\n';
        return status;
    }};
}

}  // namespace cryptomatte::cli
