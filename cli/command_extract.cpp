// cryptomatte extract FILE --select LIST -o OUT: one matte, written as EXR or by
// extension through OpenImageIO.
#include "commands.h"
#include "console.h"

#include <cryptomatte/file.h>
#include <cryptomatte/image_io.h>
#include <cryptomatte/matte.h>
#include <cryptomatte/matte_list.h>

#include <fmt/format.h>

namespace cryptomatte::cli {

Command add_extract_command(CLI::App& app) {
    struct Options {
        std::string file;
        std::string layer;
        std::string select;
        std::string output;
        bool clamp = false;
        bool allow_half = false;
        bool no_manifest = false;
        int threads = 0;
    };
    auto options = std::make_shared<Options>();
    CLI::App* cmd = app.add_subcommand("extract", "Write the matte of a selection of names");
    cmd->add_option("FILE", options->file, "Cryptomatte EXR")->required();
    cmd->add_option("-l,--layer", options->layer,
                    "Cryptomatte type (may be left out when the file holds only one)");
    cmd->add_option("-s,--select", options->select,
                    "Matte list, as in the Nuke gizmo: names, wildcards, -exclusions, <float> IDs "
                    "(docs/matte-list.md)")
        ->required();
    cmd->add_option("-o,--output", options->output,
                    "Output image: .exr (float), .png (16-bit), .tif (float), ...")
        ->required();
    cmd->add_flag("--clamp", options->clamp, "Clamp the matte to [0, 1]");
    cmd->add_flag("--allow-half", options->allow_half,
                  "Decode half-float rank channels anyway (IDs may not match)");
    cmd->add_flag("--no-manifest", options->no_manifest,
                  "Ignore the manifest: names are hashed, wildcards match nothing");
    cmd->add_option("-j,--threads", options->threads, "Threads (0: all cores)")
        ->check(CLI::NonNegativeNumber);

    return {cmd, [options] {
        OpenOptions open;
        open.allow_half_ranks = options->allow_half;
        open.load_manifests = !options->no_manifest;
        const CryptomatteFile file = CryptomatteFile::open(options->file, open);
        const CryptomatteType& type = file.type(options->layer);
        print_warnings(file.warnings());
        print_warnings(type.warnings);

        WriteOptions write;
        write.inputs = {file.path()};
        if (type.manifest_source == ManifestSource::Sidecar) write.inputs.push_back(type.sidecar_path);
        check_output_path(options->output, write);

        MatteList selection;
        try {
            selection = MatteList::parse(options->select);
        } catch (const Error& e) {
            throw e.with_context(options->file, type.name());
        }

        MatteOptions matte_options;
        matte_options.clamp = options->clamp;
        matte_options.threads = options->threads;
        Warnings selection_warnings;
        const IdSet ids = selection.resolve(type.manifest.get(), &selection_warnings);
        for (Warning& w : selection_warnings) {
            w.file = options->file;
            w.layer = type.name();
        }
        print_warnings(selection_warnings);
        FloatImage matte = compute_matte(file, type, ids, matte_options);
        matte.metadata["cryptomatteMatte/source"] = options->file;
        matte.metadata["cryptomatteMatte/layer"] = type.name();
        matte.metadata["cryptomatteMatte/selection"] = selection.format();

        write_image(options->output, matte, write);
        return static_cast<int>(kSuccess);
    }};
}

}  // namespace cryptomatte::cli
