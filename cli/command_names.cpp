// cryptomatte names FILE [PATTERN...]: the manifest names a selection matches, with IDs.
// Like grep, exit 1 when a given pattern matches nothing.
#include "commands.h"
#include "console.h"
#include "inputs.h"

#include "json_output.h"
#include "validators.h"

#include <cryptomatte/coverage_stats.h>
#include <cryptomatte/error.h>
#include <cryptomatte/file.h>
#include <cryptomatte/manifest_tree.h>
#include <cryptomatte/matte_list.h>

#include <fmt/format.h>

#include <map>

namespace cryptomatte::cli {

namespace {

struct NamesOptions {
    std::string file;
    std::string type;  // -l, --layer, --type
    std::vector<std::string> patterns;
    bool count = false;
    bool quoted = false;
    bool json = false;
    bool nuke_node = false;
    bool stats = false;    // per name: pixels, coverage area, top-rank pixels, box
    bool visible = false;  // only the names some pixel holds
    bool tree = false;     // the hierarchy, split at `separators`
    std::string separators = "/:";
    InputOptions input;
};

struct Matched {
    const CryptomatteType* type;
    const ManifestEntry* entry;
    const IdFigures* figures = nullptr;  // with --stats or --visible; null when no pixel holds it
};

// A name some pixel of a frame holds, kept for the union over a sequence (--visible).
struct VisibleName {
    std::string type;
    std::string name;
    Id id = 0;
    IdFigures figures;
};

// What one frame of `names` gives the batch: its JSON, and the names it shows for the union.
struct FrameNames {
    nlohmann::ordered_json json;
    std::vector<VisibleName> visible;
};

CLI::App* add_names_options(CLI::App& app, NamesOptions& o) {
    CLI::App* cmd = app.add_subcommand("names", "List the manifest names a selection matches");
    cmd->add_option("FILE", o.file, "Cryptomatte EXR or sequence pattern")->required();
    cmd->add_option("PATTERN", o.patterns, "Matte lists (names, wildcards, -exclusions); default: every name");
    cmd->add_option("-l,--layer,--type", o.type, "Cryptomatte type (default: every type)");
    CLI::Option* count = cmd->add_flag("--count", o.count, "Print only how many names match");
    cmd->add_flag("--quoted", o.quoted, "Print each name as a matte-list entry (quoted, escaped), to paste into --select")
        ->excludes(count);
    CLI::Option* json = cmd->add_flag("--json", o.json, "Print JSON (schema in docs/cli.md)");
    cmd->add_flag("--nuke-node", o.nuke_node,
                  "Print a Cryptomatte gizmo keying the names that match, to paste into Nuke's node graph")
        ->excludes(count)
        ->excludes(json)
        ->excludes("--quoted");
    cmd->add_flag("--stats", o.stats,
                  "Add per name: pixels holding it, coverage area (the sum of its matte), pixels where it is the top "
                  "rank, and bounding box")
        ->excludes(count)
        ->excludes("--quoted")
        ->excludes("--nuke-node");
    cmd->add_flag("--visible", o.visible,
                  "Only the names some pixel holds; for a sequence, the union over its frames, listed once "
                  "(per-frame figures in --json)");
    CLI::Option* tree = cmd->add_flag("--tree", o.tree,
                                      "Print the names as a tree by namespace, split before each separator (with "
                                      "--json, nested)")
                            ->excludes(count)
                            ->excludes("--quoted")
                            ->excludes("--nuke-node");
    cmd->add_option("--separators", o.separators, "The separators --tree splits names at")
        ->capture_default_str()
        ->needs(tree)
        ->check(core_check([](const std::string& text) { check_tree_separators(text); }, "separators"));
    add_input_options(cmd, o.input);
    return cmd;
}

std::string bbox_text(const Box& box) {
    return box.empty() ? "-" : fmt::format("{},{},{},{}", box.xmin, box.ymin, box.xmax, box.ymax);
}

nlohmann::ordered_json bbox_json(const Box& box) {
    return box.empty() ? nlohmann::ordered_json(nullptr)
                       : nlohmann::ordered_json::array({box.xmin, box.ymin, box.xmax, box.ymax});
}

// The figures' columns of a text line: pixels, area, top-rank pixels, box.
std::string figures_text(const IdFigures& f) {
    return fmt::format("{:>9}  {:>13.4f}  {:>9}  {:<19}", f.pixels, f.area, f.top_pixels, bbox_text(f.box));
}

void add_figures_json(nlohmann::ordered_json& into, const IdFigures& f) {
    into["pixels"] = f.pixels;
    into["area"] = f.area;
    into["top_pixels"] = f.top_pixels;
    into["bbox"] = bbox_json(f.box);
}

// The tree of one type's listed names, as text: a node a line, two spaces a level, a name's
// hex ID after it, how many names a node with children holds, and with --stats its figures.
void tree_text(const ManifestTree& tree, const TreeFigures* figures, TreeIndex at, int depth,
               std::string& out) {
    if (at != 0) {
        const TreeNode& node = tree.nodes()[at];
        std::string line = std::string(static_cast<std::size_t>(2 * depth), ' ') + std::string(node.label());
        if (node.is_name) line += "  " + id_to_hex(node.id);
        if (node.child_count > 0) line += fmt::format("  ({} name{})", node.names, node.names == 1 ? "" : "s");
        if (figures) {
            const IdFigures& f = (*figures)[at];
            line += fmt::format("  pixels {} area {:.4f} top {} bbox {}", f.pixels, f.area, f.top_pixels,
                                bbox_text(f.box));
        }
        out += line + "\n";
    }
    for (const TreeIndex child : tree.children(at)) tree_text(tree, figures, child, depth + 1, out);
}

nlohmann::ordered_json tree_json(const ManifestTree& tree, const TreeFigures* figures, TreeIndex at) {
    const TreeNode& node = tree.nodes()[at];
    nlohmann::ordered_json out = {{"label", std::string(node.label())}, {"path", std::string(node.path)},
                                  {"name", node.is_name}, {"names", node.names}};
    if (node.is_name) out["hex"] = id_to_hex(node.id);
    if (figures) add_figures_json(out, (*figures)[at]);
    nlohmann::ordered_json children = nlohmann::ordered_json::array();
    for (const TreeIndex child : tree.children(at)) children.push_back(tree_json(tree, figures, child));
    out["children"] = std::move(children);
    return out;
}

// The types listed: -l's, or the file's only one; without -l, every type of a file that holds
// several (the CLI's own default), a type that cannot be decoded said, never dropped silently.
// A gizmo keys one type: without -l, the file's only one, or the error listing them.
std::vector<const CryptomatteType*> listed_types(const CryptomatteFile& file, const NamesOptions& o,
                                                 FrameContext& context) {
    std::vector<const CryptomatteType*> types;
    if (!o.type.empty() || file.types().size() == 1 || o.nuke_node) {
        types.push_back(&file.type(o.type));
        return types;
    }
    Warnings skipped;
    for (const CryptomatteType& t : file.types()) {
        if (t.usable())
            types.push_back(&t);
        else
            skipped.push_back({context.input.path.string(), t.name(), "not listed: " + t.problem, "type-not-loaded"});
    }
    context.warn(skipped);
    return types;
}

// Warns, once, of each entry that matches nothing in any of the types, as extract does; with
// several types, which were searched and which have no names to search.
void warn_unmatched(const std::vector<MatteEntry>& entries, const std::vector<const CryptomatteType*>& types,
                    FrameContext& context) {
    const bool one_type = types.size() == 1;
    for (const MatteEntry& entry : entries) {
        Warnings first;
        bool found = false;
        for (const CryptomatteType* type : types) {
            Warnings w;
            MatteList({entry}).resolve(type->manifest.get(), &w,
                                       {context.input.path.string(), one_type ? type->name() : ""});
            if (w.empty()) found = true;
            if (first.empty()) first = std::move(w);
        }
        if (found) continue;
        if (one_type) {
            context.warn(first);
            continue;
        }
        std::vector<std::string> searched, nameless;
        for (const CryptomatteType* type : types)
            (type->manifest && !type->manifest->empty() ? searched : nameless).push_back(type->name());
        std::string message = searched.empty()
                                  ? fmt::format("{} matches no name: no type has a manifest", entry.format())
                                  : fmt::format("{} matches no name in {}", entry.format(), or_list(searched));
        if (!searched.empty() && !nameless.empty())
            message += fmt::format("; {} {} no manifest", or_list(nameless), nameless.size() == 1 ? "has" : "have");
        context.warn({{context.input.path.string(), {}, message, first.empty() ? "" : first.front().code}});
    }
}

// The names as text: IDs and names, a type column as wide as its longest name when several
// types are listed (so the names line up), or matte-list entries with --quoted.
std::string names_text(const std::vector<Matched>& matched, bool one_type, bool quoted, bool stats) {
    std::string text;
    std::size_t type_width = 0;
    for (const Matched& m : matched) type_width = std::max(type_width, m.type->name().size());
    for (const Matched& m : matched) {
        if (quoted) {
            text += MatteEntry::name(m.entry->name).format() + "\n";
            continue;
        }
        text += id_to_hex(m.entry->id) + "  ";
        if (!one_type) text += fmt::format("{:<{}}  ", m.type->name(), type_width);
        if (stats) text += figures_text(m.figures ? *m.figures : IdFigures{}) + "  ";
        text += m.entry->name + "\n";
    }
    return text;
}

// The header line of --stats text.
std::string stats_header(bool one_type, std::size_t type_width) {
    return fmt::format("{:<8}  {}{:>9}  {:>13}  {:>9}  {:<19}  name\n", "id",
                       one_type ? std::string() : fmt::format("{:<{}}  ", "type", type_width), "pixels", "area",
                       "top", "bbox");
}

// One frame's names, printed (or returned as JSON) as the options ask.
FrameNames list_frame(const NamesOptions& o, const MatteList& selection, const std::vector<MatteEntry>& given,
                      bool any_sequence, FrameContext& context) {
    const CryptomatteFile file = context.open();
    context.warn(file.warnings());
    const std::vector<const CryptomatteType*> types = listed_types(file, o, context);
    const bool one_type = types.size() == 1;
    // Every pixel the file holds, overscan included, once per type.
    std::vector<CoverageStats> stats(types.size());
    if (o.stats || o.visible)
        for (std::size_t t = 0; t < types.size(); ++t)
            stats[t] = coverage_stats(file, *types[t], types[t]->data_window, context.threads);
    std::vector<Matched> matched;
    for (std::size_t t = 0; t < types.size(); ++t) {
        const CryptomatteType* type = types[t];
        context.warn(type->warnings);
        const IdSet ids = selection.resolve(type->manifest.get());  // warned below, once
        for (const ManifestEntry& e : type->manifest->entries()) {
            if (!ids.count(e.id)) continue;
            const IdFigures* figures = stats[t].find(e.id);
            if (!o.visible || figures) matched.push_back({type, &e, figures});
        }
    }
    warn_unmatched(given, types, context);
    // A sequence's visible names are listed once, after every frame (print_visible_union): only
    // then does each frame keep them.
    const bool union_later = o.visible && any_sequence;
    FrameNames result;
    if (union_later)
        for (const Matched& m : matched)
            if (m.figures) result.visible.push_back({m.type->name(), m.entry->name, m.entry->id, *m.figures});

    nlohmann::ordered_json json = {
        {"file", context.input.path.string()},
        {"frame", frame_json(context.input)},
        {"layer", one_type ? nlohmann::ordered_json(types.front()->name()) : nlohmann::ordered_json(nullptr)},
        {"count", matched.size()}};
    if (o.tree) {
        // One tree per type, of the names listed.
        nlohmann::ordered_json trees = nlohmann::ordered_json::array();
        std::string text;
        for (std::size_t t = 0; t < types.size(); ++t) {
            Manifest listed;
            for (const Matched& m : matched)
                if (m.type == types[t]) listed.add(m.entry->name, m.entry->id);
            const ManifestTree tree(listed, o.separators);
            TreeFigures figures;
            if (o.stats) figures = tree.subtree_figures(stats[t]);
            const TreeFigures* shown = o.stats ? &figures : nullptr;
            if (o.json) {
                nlohmann::ordered_json one = tree_json(tree, shown, 0);
                one["type"] = types[t]->name();
                trees.push_back(std::move(one));
            } else {
                if (!one_type) text += types[t]->name() + "\n";
                tree_text(tree, shown, 0, one_type ? -1 : 0, text);
            }
        }
        if (o.json) json["trees"] = std::move(trees);
        else if (!union_later) context.out(text);
    } else if (o.nuke_node) {
        std::vector<MatteEntry> names;
        for (const Matched& m : matched) names.push_back(MatteEntry::name(m.entry->name));
        if (!names.empty()) context.out(nuke_cryptomatte_node(types.front()->name(), MatteList(names).format()));
    } else if (o.json) {
        nlohmann::ordered_json names = nlohmann::ordered_json::array();
        if (!o.count)
            for (const Matched& m : matched) {
                nlohmann::ordered_json one = {{"name", m.entry->name}, {"hex", id_to_hex(m.entry->id)},
                                              {"id", static_cast<double>(id_to_float(m.entry->id))},
                                              {"type", m.type->name()},
                                              {"entry", MatteEntry::name(m.entry->name).format()}};
                if (o.stats || o.visible) add_figures_json(one, m.figures ? *m.figures : IdFigures{});
                names.push_back(std::move(one));
            }
        json["names"] = names;
    } else if (o.count && !union_later) {
        context.out(any_sequence ? fmt::format("{} {}\n", context.input.path.string(), matched.size())
                                 : fmt::format("{}\n", matched.size()));
    } else if (!union_later) {
        std::size_t type_width = 4;
        for (const Matched& m : matched) type_width = std::max(type_width, m.type->name().size());
        if (o.stats && !matched.empty()) context.out(stats_header(one_type, type_width));
        context.out(names_text(matched, one_type, o.quoted, o.stats));
    }
    result.json = std::move(json);
    return result;
}

// The names some frame of a sequence holds, each once (by type, then name), with the frames
// holding it and its figures added over them (the box their union).
std::vector<std::pair<VisibleName, std::size_t>> visible_union(const BatchResult<FrameNames>& batch) {
    std::map<std::pair<std::string, std::string>, std::pair<VisibleName, std::size_t>> all;
    for (const std::optional<FrameNames>& frame : batch.results) {
        if (!frame) continue;
        for (const VisibleName& v : frame->visible) {
            auto [it, added] = all.try_emplace({v.type, v.name}, v, 0);
            IdFigures& f = it->second.first.figures;
            if (!added) {
                f.pixels += v.figures.pixels;
                f.area += v.figures.area;
                f.top_pixels += v.figures.top_pixels;
                f.box = f.box.united(v.figures.box);
            }
            ++it->second.second;
        }
    }
    std::vector<std::pair<VisibleName, std::size_t>> out;
    for (auto& [key, value] : all) out.push_back(std::move(value));
    return out;
}

// --visible on a sequence: the union as text (a "frames" column: how many frames hold the name)
// or as the JSON's top-level "visible" list.
void print_visible_union(const NamesOptions& o, const BatchResult<FrameNames>& batch, nlohmann::ordered_json& extra) {
    const auto names = visible_union(batch);
    if (o.json) {
        nlohmann::ordered_json list = nlohmann::ordered_json::array();
        for (const auto& [v, frames] : names) {
            nlohmann::ordered_json one = {{"name", v.name}, {"hex", id_to_hex(v.id)}, {"type", v.type},
                                          {"frames", frames}};
            add_figures_json(one, v.figures);
            list.push_back(std::move(one));
        }
        extra["visible"] = std::move(list);
        return;
    }
    if (o.count) {
        fmt::print("{}\n", names.size());
        return;
    }
    if (o.tree) {
        // A tree per type of the union, the figures added over the frames.
        std::map<std::string, std::vector<const VisibleName*>> by_type;
        for (const auto& [v, frames] : names) by_type[v.type].push_back(&v);
        std::string text;
        for (const auto& [type, listed] : by_type) {
            Manifest manifest;
            CoverageStats stats;
            for (const VisibleName* v : listed) {
                manifest.add(v->name, v->id);
                stats.ids.push_back(v->figures);
                stats.ids.back().id = v->id;
            }
            std::sort(stats.ids.begin(), stats.ids.end(), [](const IdFigures& a, const IdFigures& b) { return a.id < b.id; });
            const ManifestTree tree(manifest, o.separators);
            const TreeFigures figures = tree.subtree_figures(stats);
            if (by_type.size() > 1) text += type + "\n";
            tree_text(tree, o.stats ? &figures : nullptr, 0, by_type.size() > 1 ? 0 : -1, text);
        }
        fmt::print("{}", text);
        return;
    }
    std::string text;
    if (o.stats && !names.empty())
        text += fmt::format("{:<8}  {:<16}  {:>6}  {:>9}  {:>13}  {:>9}  {:<19}  name\n", "id", "type", "frames",
                            "pixels", "area", "top", "bbox");
    for (const auto& [v, frames] : names) {
        if (o.quoted) {
            text += MatteEntry::name(v.name).format() + "\n";
            continue;
        }
        text += fmt::format("{}  {:<16}  {:>6}  ", id_to_hex(v.id), v.type, frames);
        if (o.stats) text += figures_text(v.figures) + "  ";
        text += v.name + "\n";
    }
    fmt::print("{}", text);
}

}  // namespace

Command add_names_command(CLI::App& app) {
    auto options = std::make_shared<NamesOptions>();
    CLI::App* cmd = add_names_options(app, *options);
    return {cmd, [options] {
        // One list of all patterns; re-resolved per frame, since names change over a shot.
        std::vector<MatteEntry> entries;
        for (const std::string& text : options->patterns) {
            const MatteList list = MatteList::parse(text);
            entries.insert(entries.end(), list.entries().begin(), list.entries().end());
        }
        const std::vector<MatteEntry> given = entries;
        if (given.empty()) entries.push_back(MatteEntry::pattern("*"));
        const MatteList selection(entries);

        const Inputs inputs = resolve_inputs({options->file}, options->input);
        // The gizmo keys one list on every frame: the names of one frame would be a silent guess.
        if (options->nuke_node && inputs.any_sequence)
            throw UsageError("--nuke-node lists the names of one file, not of a sequence");
        const auto batch = run_batch(inputs.frames, [&](FrameContext& context) {
            return list_frame(*options, selection, given, inputs.any_sequence, context);
        }, batch_options(options->input, inputs, "names"));

        nlohmann::ordered_json extra;
        if (options->visible && inputs.any_sequence) print_visible_union(*options, batch, extra);
        if (options->json) {
            std::vector<std::optional<nlohmann::ordered_json>> results;
            for (const auto& r : batch.results) results.push_back(r ? std::optional(r->json) : std::nullopt);
            print_files_json(inputs.frames, results, batch.summary, std::move(extra));
        }
        if (batch_exit_code(batch.summary) != 0) return batch_exit_code(batch.summary);
        return batch.summary.matched_nothing.empty() ? static_cast<int>(kSuccess) : static_cast<int>(kFailure);
    }};
}

}  // namespace cryptomatte::cli
