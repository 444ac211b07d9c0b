// cryptomatte extract / decrypt: mattes by name, straight from the rank channels.
//   extract FILE -s LIST -o OUT         one matte (the union of the selection) in channel A
//   extract FILE --all|--split -o OUT   Decryptomatte: one channel per name, or one file per
//   decrypt FILE ...                    name when OUT holds {name}
#include "commands.h"
#include "console.h"
#include "inputs.h"

#include <cryptomatte/file.h>
#include <cryptomatte/image_io.h>
#include <cryptomatte/matte.h>
#include <cryptomatte/matte_list.h>
#include <cryptomatte/nodes/decryptomatte.h>

#include <fmt/format.h>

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
    std::string prefix;
    InputOptions input;
};

constexpr std::string_view kNameToken = "{name}";

std::filesystem::path with_name(const std::filesystem::path& pattern, const std::string& channel) {
    std::string text = pattern.string();
    for (auto at = text.find(kNameToken); at != std::string::npos; at = text.find(kNameToken))
        text.replace(at, kNameToken.size(), channel);
    return text;
}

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
    cmd->add_flag("--clamp", o.clamp, "Clamp mattes to [0, 1]");
    cmd->add_option("--prefix", o.prefix, "Put before every Decryptomatte channel name, e.g. 'matte.'")
        ->check(CLI::Validator(
            [](std::string& text) -> std::string {
                try {
                    check_channel_prefix(text);
                    return {};
                } catch (const Error& e) {
                    return e.reason();
                }
            },
            "", "prefix"));
    add_open_options(cmd, o.open);
    add_input_options(cmd, o.input);
    add_skip_existing_option(cmd, o.input);
}

void extract_frame(const ExtractOptions& o, bool decrypt, const std::string& label, FrameContext& context,
                   const std::filesystem::path& output) {
    const CryptomatteFile file = CryptomatteFile::open(context.input.path, o.open);
    const CryptomatteType& type = file.type(o.type);
    context.warn(file.warnings());
    context.warn(type.warnings);

    WriteOptions write;
    write.inputs = {file.path()};
    write.compression = o.compression;
    write.threads = context.threads;
    if (type.manifest_source == ManifestSource::Sidecar) write.inputs.push_back(type.sidecar_path);
    MatteOptions matte_options;
    matte_options.clamp = o.clamp;
    matte_options.threads = context.threads;
    const std::string source = context.input.path.string();
    Warnings warnings;

    if (!decrypt) {
        if (skip_finished(context, o.input, {output})) return;
        check_output_path(output, write);
        MatteList selection;
        try {
            selection = MatteList::parse(o.select);
        } catch (const Error& e) {
            throw e.with_context(source, type.name());
        }
        const IdSet ids = selection.resolve(type.manifest.get(), &warnings);
        context.warn_selection(warnings, type.name());
        FloatImage matte = compute_matte(file, type, ids, matte_options);
        matte.metadata["cryptomatteMatte/source"] = source;
        matte.metadata["cryptomatteMatte/layer"] = type.name();
        matte.metadata["cryptomatteMatte/selection"] = selection.format();
        write_image(output, matte, write);
        return;
    }

    Decryptomatte node;
    node.parameters().set("layer", type.name());
    node.parameters().set("matte_list", o.select);
    node.parameters().set("all", o.all);
    node.parameters().set("prefix", o.prefix);
    std::vector<DecryptChannel> channels;
    try {
        channels = node.plan(*type.manifest, &warnings);
    } catch (const Error& e) {
        throw e.with_context(source, type.name());
    }
    context.warn_selection(warnings, type.name());
    // An empty selection would write a file without channels.
    if (channels.empty()) throw Error(source, type.name(), "nothing selected");
    const bool split = output.string().find(kNameToken) != std::string::npos;
    std::vector<std::filesystem::path> written;
    for (const DecryptChannel& c : channels)
        if (split) written.push_back(with_name(output, c.stem));
    if (!split) written.push_back(output);
    if (skip_finished(context, o.input, written)) return;
    if (split) {
        for (const DecryptChannel& c : channels) check_output_path(with_name(output, c.stem), write);
    } else {
        check_output_format(output, label, {channels.size()});
        check_output_path(output, write);
    }

    std::vector<IdSet> sets;
    std::vector<std::string> names;
    for (const DecryptChannel& c : channels) {
        sets.push_back(c.ids);
        names.push_back(c.channel);
    }
    const bool exr = output.extension() == ".exr" || output.extension() == ".EXR";
    if (!split && exr) {
        // Hundreds of full-size channels need not fit in memory: stream them to the file.
        FloatImage metadata;
        metadata.metadata["cryptomatteMatte/source"] = source;
        record_decrypt_metadata(metadata, type.name(), channels);
        ExrStreamWriter writer(output, type.display_window, type.display_window, names, metadata.metadata, write);
        stream_mattes(file, type, sets, matte_options, names, [&](const FloatImage& block) { writer.write(block); });
        writer.commit();
        return;
    }
    FloatImage mattes = compute_mattes(file, type, sets, matte_options, names);
    if (!split) {
        mattes.metadata["cryptomatteMatte/source"] = source;
        record_decrypt_metadata(mattes, type.name(), channels);
        write_image(output, mattes, write);
        return;
    }
    for (std::size_t c = 0; c < channels.size(); ++c) {
        FloatImage one(mattes.window, mattes.display_window, {"A"});
        std::copy_n(mattes.plane(c), mattes.plane_size(), one.plane(0));
        one.metadata["cryptomatteMatte/source"] = source;
        one.metadata["cryptomatteMatte/layer"] = type.name();
        one.metadata["cryptomatteMatte/name"] = channels[c].name;
        write_image(with_name(output, channels[c].stem), one, write);
    }
}

Command add_extract_like(CLI::App& app, const char* name, const char* help, bool decrypt_only) {
    auto options = std::make_shared<ExtractOptions>();
    CLI::App* cmd = app.add_subcommand(name, help);
    add_extract_options(cmd, *options, decrypt_only);
    return {cmd, [options, decrypt_only, label = std::string(name)] {
        const ExtractOptions& o = *options;
        const bool decrypt = decrypt_only || o.all || o.split ||
                             o.output.find(kNameToken) != std::string::npos;
        if (!decrypt && o.select.empty())
            throw UsageError("give a selection with --select, or --all for every name");
        // One channel per file unless every name goes into one multichannel file (checked
        // per frame, once the names are known).
        const bool one_channel = !decrypt || o.output.find(kNameToken) != std::string::npos;
        check_output_option(o.output, label, {one_channel ? 1u : 0u});
        const Inputs inputs = resolve_inputs({o.file}, o.input);
        const auto outputs = resolve_outputs(o.output, inputs);
        const auto batch = run_batch(inputs.frames, [&](FrameContext& context) {
            extract_frame(o, decrypt, label, context, outputs[context.index]);
        }, batch_options(o.input, inputs, label));
        return batch_exit_code(batch);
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
