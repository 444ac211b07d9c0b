// cryptomatte names FILE [PATTERN...]: the manifest names a selection matches, with IDs.
// Like grep, exit 1 when a given pattern matches nothing.
#include "commands.h"
#include "console.h"
#include "inputs.h"

#include "json_output.h"

#include <cryptomatte/error.h>
#include <cryptomatte/file.h>
#include <cryptomatte/matte_list.h>

#include <fmt/format.h>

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
    InputOptions input;
};

struct Matched {
    const CryptomatteType* type;
    const ManifestEntry* entry;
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
    add_input_options(cmd, o.input);
    return cmd;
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
std::string names_text(const std::vector<Matched>& matched, bool one_type, bool quoted) {
    std::string text;
    std::size_t type_width = 0;
    for (const Matched& m : matched) type_width = std::max(type_width, m.type->name().size());
    for (const Matched& m : matched) {
        if (quoted)
            text += MatteEntry::name(m.entry->name).format() + "\n";
        else if (one_type)
            text += fmt::format("{}  {}\n", id_to_hex(m.entry->id), m.entry->name);
        else
            text += fmt::format("{}  {:<{}}  {}\n", id_to_hex(m.entry->id), m.type->name(), type_width, m.entry->name);
    }
    return text;
}

// One frame's names, printed (or returned as JSON) as the options ask.
nlohmann::ordered_json list_frame(const NamesOptions& o, const MatteList& selection,
                                  const std::vector<MatteEntry>& given, bool any_sequence, FrameContext& context) {
    const CryptomatteFile file = CryptomatteFile::open(context.input.path);
    context.warn(file.warnings());
    const std::vector<const CryptomatteType*> types = listed_types(file, o, context);
    const bool one_type = types.size() == 1;
    std::vector<Matched> matched;
    for (const CryptomatteType* type : types) {
        context.warn(type->warnings);
        const IdSet ids = selection.resolve(type->manifest.get());  // warned below, once
        for (const ManifestEntry& e : type->manifest->entries())
            if (ids.count(e.id)) matched.push_back({type, &e});
    }
    warn_unmatched(given, types, context);

    nlohmann::ordered_json json = {
        {"file", context.input.path.string()},
        {"frame", frame_json(context.input)},
        {"layer", one_type ? nlohmann::ordered_json(types.front()->name()) : nlohmann::ordered_json(nullptr)},
        {"count", matched.size()}};
    if (o.nuke_node) {
        std::vector<MatteEntry> names;
        for (const Matched& m : matched) names.push_back(MatteEntry::name(m.entry->name));
        if (!names.empty()) context.out(nuke_cryptomatte_node(types.front()->name(), MatteList(names).format()));
    } else if (o.json) {
        nlohmann::ordered_json names = nlohmann::ordered_json::array();
        if (!o.count)
            for (const Matched& m : matched)
                names.push_back({{"name", m.entry->name}, {"hex", id_to_hex(m.entry->id)},
                                 {"id", static_cast<double>(id_to_float(m.entry->id))},
                                 {"type", m.type->name()}, {"entry", MatteEntry::name(m.entry->name).format()}});
        json["names"] = names;
    } else if (o.count) {
        context.out(any_sequence ? fmt::format("{} {}\n", context.input.path.string(), matched.size())
                                 : fmt::format("{}\n", matched.size()));
    } else {
        context.out(names_text(matched, one_type, o.quoted));
    }
    return json;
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
        auto batch = run_batch(inputs.frames, [&](FrameContext& context) {
            return list_frame(*options, selection, given, inputs.any_sequence, context);
        }, batch_options(options->input, inputs, "names"));

        if (options->json) print_files_json(inputs.frames, batch.results, batch.summary);
        if (batch_exit_code(batch.summary) != 0) return batch_exit_code(batch.summary);
        return batch.summary.matched_nothing.empty() ? static_cast<int>(kSuccess) : static_cast<int>(kFailure);
    }};
}

}  // namespace cryptomatte::cli
