// cryptomatte extract / decrypt: mattes by name, straight from the rank channels.
//   extract FILE -s LIST -o OUT         one matte (the union of the selection) in channel A
//   extract FILE --all|--split -o OUT   Decryptomatte: one channel per name, or one file per
//   decrypt FILE ...                    name when OUT holds {name}
#include "commands.h"
#include "console.h"
#include "inputs.h"
#include "json_output.h"
#include "validators.h"

#include <cryptomatte/extract.h>
#include <cryptomatte/rank_image.h>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>

namespace cryptomatte::cli {

namespace {

struct ExtractOptions {
    std::string file;
    std::string type;  // -l, --layer, --type
    std::string select;
    std::string output;
    bool all = false;
    bool split = false;
    bool clamp = false;
    OpenOptions open;
    std::string compression = "zip";
    bool half = false;
    std::string layout = "channels";
    std::string prefix;
    bool json = false;
    InputOptions input;
};

void add_extract_options(CLI::App* cmd, ExtractOptions& o, bool decrypt) {
    cmd->add_option("FILE", o.file, "Cryptomatte EXR or sequence pattern")->required();
    cmd->add_option("-l,--layer,--type", o.type, "Cryptomatte type (may be left out when the file holds only one)");
    CLI::Option* select = cmd->add_option("-s,--select", o.select,
                                   "Matte list, as in the Nuke gizmo: names, wildcards, -exclusions, "
                                   "<float> IDs (docs/matte-list.md)");
    cmd->add_flag("--all", o.all, "One matte per manifest name (Decryptomatte)")->excludes(select);
    if (!decrypt) cmd->add_flag("--split", o.split, "One matte per selected name (Decryptomatte)");
    cmd->add_option("-o,--output", o.output,
                    "Output image or pattern: .exr (float), .png (16-bit), .tif (float); with "
                    "{name}, one file per matte")
        ->required();
    cmd->add_option("--compression", o.compression, "EXR output compression: none, rle, zips, zip or piz")
        ->check(CLI::IsMember(lossless_compressions()))
        ->capture_default_str();
    cmd->add_flag("--half", o.half, "EXR mattes in half floats (11 significant bits; default float, exact)");
    cmd->add_option("--layout", o.layout,
                    "Many mattes in one EXR: channels (one part, a full-frame channel per name) or parts "
                    "(one part per name, cropped to its matte; docs/cli.md)")
        ->check(CLI::IsMember({"channels", "parts"}))
        ->capture_default_str();
    cmd->add_flag("--clamp", o.clamp, "Clamp mattes to [0, 1]");
    cmd->add_option("--prefix", o.prefix, "Put before every Decryptomatte channel name, e.g. 'matte.'")
        ->check(core_check([](const std::string& text) { check_channel_prefix(text); }, "prefix"));
    cmd->add_flag("--json", o.json,
                  "Print what each frame wrote, its empty mattes and the fast paths taken, as JSON (docs/cli.md)");
    add_open_options(cmd, o.open);
    add_input_options(cmd, o.input);
    add_skip_existing_option(cmd, o.input);
}

// The frame's --json entry: {"file", "frame", "outputs", "skipped", "empty", "accelerators"}.
nlohmann::ordered_json frame_result(FrameContext& context, const std::vector<std::filesystem::path>& outputs,
                                    bool skipped, const std::vector<std::string>& empty) {
    nlohmann::ordered_json files = nlohmann::ordered_json::array();
    for (const std::filesystem::path& p : outputs) files.push_back(p.string());
    return {{"file", context.input.path.string()},
            {"frame", frame_json(context.input)},
            {"outputs", files},
            {"skipped", skipped},
            {"empty", empty},
            {"accelerators", accelerators_json(context.accelerators())}};
}

nlohmann::ordered_json extract_frame(const ExtractOptions& o, bool decrypt, const std::string& label,
                                     FrameContext& context, const std::filesystem::path& output) {
    const CryptomatteFile file = context.open(o.open);
    const CryptomatteType& type = file.type(o.type);
    context.warn(file.warnings());
    context.warn(type.warnings);
    // Half ranks decoded as asked: refused when their IDs are lost, never a black matte and exit 0.
    if (o.open.allow_half_ranks) check_half_ids(file, type, context.threads);
    const Location where{file.path().string(), type.name()};

    WriteOptions write;
    write.compression = o.compression;
    write.half = o.half;
    MatteOptions matte_options;
    matte_options.clamp = o.clamp;
    Warnings warnings;

    if (!decrypt) {
        if (skip_finished(context, o.input, {output})) return frame_result(context, {output}, true, {});
        const MatteList selection = MatteList::parse(o.select, where);
        const IdSet ids = selection.resolve(type.manifest.get(), &warnings, where);
        context.warn(warnings);  // before any output: --strict makes them errors
        extract_matte(file, type, ids, selection.format(), output, matte_options, write, std::nullopt,
                      context.threads, [&](const Warnings& found) { context.warn(found); });
        return frame_result(context, {output}, false, {});
    }

    Decryptomatte node;
    node.parameters().set("layer", type.name());
    node.parameters().set("matte_list", o.select);
    node.parameters().set("all", o.all);
    node.parameters().set("prefix", o.prefix);
    const std::vector<DecryptChannel> channels = node.plan(*type.manifest, &warnings, where);
    context.warn(warnings);
    const std::vector<std::filesystem::path> outputs = decrypt_outputs(output, channels);
    if (skip_finished(context, o.input, outputs)) return frame_result(context, outputs, true, {});
    DecryptRequest request;
    request.channels = channels;
    request.output = output;
    request.layout = o.layout == "parts" ? DecryptLayout::Parts : DecryptLayout::Channels;
    request.matte = matte_options;
    request.write = write;
    request.caller = label;
    const std::vector<std::string> empty = write_decrypt(file, type, request, context.threads);
    if (!empty.empty() && !o.json) {
        // Said, not silent: these files or parts hold a single zero pixel.
        const std::size_t shown = std::min<std::size_t>(empty.size(), 5);
        context.out(fmt::format("{}: {} of {} mattes are 0 everywhere, written with a one-pixel window: {}{}\n",
                                output.string(), empty.size(), channels.size(),
                                fmt::join(empty.begin(), empty.begin() + static_cast<std::ptrdiff_t>(shown), ", "),
                                empty.size() > shown ? ", ..." : ""));
    }
    return frame_result(context, outputs, false, empty);
}

Command add_extract_like(CLI::App& app, const char* name, const char* help, bool decrypt_only) {
    auto options = std::make_shared<ExtractOptions>();
    CLI::App* cmd = app.add_subcommand(name, help);
    add_extract_options(cmd, *options, decrypt_only);
    return {cmd, [options, decrypt_only, label = std::string(name)] {
        const ExtractOptions& o = *options;
        const bool per_channel = is_per_channel_pattern(o.output);
        const bool decrypt = decrypt_only || o.all || o.split || per_channel;
        if (!decrypt && o.select.empty())
            throw UsageError("give a selection with --select, or --all for every name");
        // One channel per file unless every name goes into one multichannel file (checked
        // per frame, once the names are known).
        const bool one_channel = !decrypt || per_channel;
        check_output_option(o.output, label, {one_channel ? 1u : 0u});
        const bool exr = output_format(o.output) == ImageFormat::Exr;  // checked just above
        if (o.layout == "parts" && (!decrypt || per_channel || !exr))
            throw UsageError(!decrypt     ? "--layout parts: one matte is one image; use it with --all or --split"
                             : per_channel ? "--layout parts writes one file; a {name} output writes one per name"
                                           : "--layout parts: parts are EXR only; use .exr");
        if (o.half && !exr) throw UsageError("--half: half floats are EXR only; use .exr");
        const Inputs inputs = resolve_inputs({o.file}, o.input);
        const auto outputs = resolve_outputs(o.output, inputs);
        auto batch = run_batch(inputs.frames, [&](FrameContext& context) {
            return extract_frame(o, decrypt, label, context, outputs[context.index]);
        }, batch_options(o.input, inputs, label));
        if (o.json) print_files_json(inputs.frames, batch.results, batch.summary);
        return batch_exit_code(batch.summary);
    }};
}

}  // namespace

Command add_extract_command(CLI::App& app) {
    return add_extract_like(app, "extract", "Write the matte of a selection of names", false);
}

Command add_decrypt_command(CLI::App& app) {
    return add_extract_like(app, "decrypt",
                            "Decryptomatte: one matte channel (or file, with {name}) per name", true);
}

}  // namespace cryptomatte::cli
