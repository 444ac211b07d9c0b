// cryptomatte encrypt: build a Cryptomatte from mattes and names, or add names to one,
// through the Encryptomatte node.
#include "commands.h"
#include "console.h"
#include "inputs.h"
#include "node_options.h"

#include <cryptomatte/frame.h>
#include <cryptomatte/image_io.h>
#include <cryptomatte/nodes/encryptomatte.h>
#include <cryptomatte/writer.h>

#include <fmt/format.h>

namespace cryptomatte::cli {

namespace {

struct MatteSpec {
    std::string name;
    std::string path;
    std::string channel;  // empty: the node's matte_channel
};

// NAME=PATH[:CHANNEL]
MatteSpec parse_matte_spec(const std::string& text) {
    const auto equals = text.find('=');
    if (equals == std::string::npos || equals == 0 || equals + 1 == text.size())
        throw UsageError(fmt::format("--add '{}': expected NAME=MATTE[:CHANNEL]", text));
    MatteSpec spec{text.substr(0, equals), text.substr(equals + 1), {}};
    // A channel suffix only when what follows the last ':' is not part of an existing path.
    const auto colon = spec.path.rfind(':');
    if (colon != std::string::npos && !std::filesystem::exists(spec.path)) {
        spec.channel = spec.path.substr(colon + 1);
        spec.path.resize(colon);
    }
    return spec;
}

}  // namespace

Command add_encrypt_command(CLI::App& app) {
    struct Options {
        std::string into;
        std::vector<std::string> add;
        std::string output;
        int threads = 0;
        std::unique_ptr<NodeOptions> node;
    };
    auto options = std::make_shared<Options>();
    CLI::App* cmd = app.add_subcommand("encrypt", "Encryptomatte: build or extend a Cryptomatte from mattes");
    cmd->add_option("--into", options->into, "Cryptomatte EXR to extend (default: a new type)");
    cmd->add_option("--add", options->add,
                    "NAME=MATTE[:CHANNEL], repeatable, applied in order (channel default A)")
        ->required();
    cmd->add_option("-o,--output", options->output, "Output EXR")->required();
    cmd->add_option("-j,--threads", options->threads, "Threads (0: all cores)")->check(CLI::NonNegativeNumber);
    options->node = std::make_unique<NodeOptions>(cmd, Encryptomatte(),
                                                  std::map<std::string, std::string>{{"layer", "-l,--layer,--type"}},
                                                  std::vector<std::string>{"name"});

    return {cmd, [options] {
        check_output_option(options->output, "encrypt", {0, true});
        Encryptomatte node;
        options->node->apply(node);
        CryptomatteWriteOptions write;
        Frame frame;
        if (!options->into.empty()) {
            OpenOptions open;
            open.threads = options->threads;
            const CryptomatteFile file = CryptomatteFile::open(options->into, open);
            write.inputs.push_back(file.path());
            frame = load_frame(file, {}, options->threads);
            print_warnings(frame.warnings);
        }
        std::vector<MatteSpec> specs;
        for (const std::string& text : options->add) specs.push_back(parse_matte_spec(text));
        for (const MatteSpec& s : specs) write.inputs.emplace_back(s.path);
        check_output_path(options->output, WriteOptions{write.inputs});

        const std::string default_channel = node.parameters().get_string("matte_channel");
        for (const MatteSpec& spec : specs) {
            Frame matte;
            matte.image = read_image(spec.path);
            matte.source = spec.path;
            node.parameters().set("name", spec.name);
            node.parameters().set("matte_channel", spec.channel.empty() ? default_channel : spec.channel);
            if (!matte.image.find_channel(node.parameters().get_string("matte_channel")) &&
                matte.image.channels.size() == 1 && spec.channel.empty())
                node.parameters().set("matte_channel", matte.image.channels.front());  // a grey image
            const Frame* inputs[] = {&frame, &matte};
            frame = node.evaluate(inputs, std::nullopt, options->threads);
        }
        write_frame(options->output, std::move(frame), write, options->threads);
        return static_cast<int>(kSuccess);
    }};
}

}  // namespace cryptomatte::cli
