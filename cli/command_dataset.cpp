// cryptomatte dataset RENDERS... -o DIR: segmentation datasets for machine learning (COCO
// instances, 16-bit label maps) from any Cryptomatte render; docs/dataset.md.
#include "commands.h"
#include "console.h"
#include "inputs.h"
#include "validators.h"

#include <cryptomatte/dataset.h>
#include <cryptomatte/dataset_writer.h>

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <charconv>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

namespace cryptomatte::cli {

namespace {

struct DatasetOptions {
    std::vector<std::string> renders;
    std::string output;
    std::string type;
    std::string select;
    std::string categories;
    std::string categories_from;
    std::string formats = "coco";
    std::string rle = "string";
    std::uint64_t min_area = 1;
    std::string soft_format = "exr";
    std::optional<std::string> image;  // --image [LAYER]: "" for the beauty
    std::string display;
    std::string view;
    std::string shard;  // I/N
    bool overwrite = false;
    std::vector<std::string> shards;  // dataset merge DIR...
    OpenOptions open;
    InputOptions input;
};

DatasetFormats parse_formats(const std::string& text) {
    try {
        return parse_dataset_formats(text);
    } catch (const Error& e) {
        throw UsageError("--formats: " + e.reason());
    }
}

// --shard I/N as (I, N), 1 <= I <= N.
std::pair<std::size_t, std::size_t> parse_shard(const std::string& text) {
    const auto bad = [&] { return UsageError(fmt::format("--shard: '{}' is not I/N with 1 <= I <= N, e.g. 2/8", text)); };
    const std::size_t slash = text.find('/');
    if (slash == std::string::npos) throw bad();
    const auto number = [&](std::string_view digits) {
        std::size_t value = 0;
        const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
        if (digits.empty() || ec != std::errc() || end != digits.data() + digits.size() || digits.front() == '+')
            throw bad();
        return value;
    };
    const std::size_t i = number(std::string_view(text).substr(0, slash));
    const std::size_t n = number(std::string_view(text).substr(slash + 1));
    if (i < 1 || i > n) throw bad();
    return {i, n};
}

}  // namespace

Command add_dataset_command(CLI::App& app) {
    auto options = std::make_shared<DatasetOptions>();
    DatasetOptions& o = *options;
    CLI::App* cmd = app.add_subcommand(
        "dataset", "Segmentation datasets for machine learning: COCO instances and label maps (docs/dataset.md)");
    cmd->add_option("RENDERS", o.renders, "Cryptomatte EXRs or sequence patterns");
    // Required, as merge's is: checked when the command runs, so that 'dataset merge -o' is merge's.
    cmd->add_option("-o,--output", o.output, "The dataset's folder (required)");
    cmd->add_option("-l,--layer,--type", o.type, "Cryptomatte type (may be left out when the file holds only one)");
    cmd->add_option("-s,--select", o.select, "Only these names are instances: a matte list (docs/matte-list.md)");
    CLI::Option* map = cmd->add_option("--categories", o.categories,
                                       "A JSON object of matte lists to categories, the first match winning; "
                                       "names none matches are left out");
    cmd->add_option("--categories-from", o.categories_from,
                    "namespace: each name's part before its last ':' or '/'")
        ->check(CLI::IsMember({"namespace"}))
        ->excludes(map);
    cmd->add_option("--formats", o.formats, "coco, labels, panoptic, soft, or several: coco,labels")
        ->capture_default_str();
    cmd->add_option("--soft-format", o.soft_format,
                    "Soft masks (--formats soft): exr (one part per instance) or png (16-bit, one per instance)")
        ->check(CLI::IsMember({"exr", "png"}))
        ->capture_default_str();
    cmd->add_option("--image", o.image,
                    "Write each frame as an 8-bit PNG through the OpenColorIO view: LAYER, or the beauty when left "
                    "out")
        ->expected(0, 1);
    cmd->add_option("--display", o.display, "The OpenColorIO display of --image (default: the config's)");
    cmd->add_option("--view", o.view, "The OpenColorIO view of --image (default: the display's first)");
    cmd->add_option("--rle", o.rle, "COCO segmentations: string (compressed, as the COCO API writes) or counts")
        ->check(CLI::IsMember({"string", "counts"}))
        ->capture_default_str();
    cmd->add_option("--min-area", o.min_area, "Instances of fewer pixels are left out")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    cmd->add_option("--shard", o.shard,
                    "I/N: annotate the I-th of N shares of the frames (every N-th from the I-th), for a farm; "
                    "'dataset merge' joins the shards");
    cmd->add_flag("--overwrite", o.overwrite, "Replace a dataset already in the folder");
    add_open_options(cmd, o.open);
    add_input_options(cmd, o.input);
    cmd->add_flag("--skip-existing", o.input.skip_existing,
                  "Keep the frames a run before finished (their records), and annotate the rest");

    CLI::App* merge = cmd->add_subcommand(
        "merge", "Join the datasets shards (--shard I/N) wrote into one, as one run over every frame would write it");
    merge->add_option("SHARDS", o.shards, "The shards' dataset folders")->required();
    merge->add_option("-o,--output", o.output, "The joined dataset's folder")->required();
    merge->add_option("--formats", o.formats, "coco, labels, panoptic, soft, or several: coco,labels")
        ->capture_default_str();
    merge->add_option("--rle", o.rle, "COCO segmentations: string or counts")
        ->check(CLI::IsMember({"string", "counts"}))
        ->capture_default_str();
    merge->add_flag("--overwrite", o.overwrite, "Replace a dataset already in the folder");

    return {cmd, [options, cmd, merge] {
        const DatasetOptions& o = *options;
        // Everything that can be wrong with the request is said before any frame is read.
        const DatasetFormats formats = parse_formats(o.formats);
        if (merge->parsed()) {
            // What annotates frames has no meaning to a merge: said, never ignored.
            if (!o.renders.empty())
                throw UsageError(fmt::format("merge: '{}' before 'merge': give the shards after it", o.renders.front()));
            for (const char* name : {"--layer", "--select", "--categories", "--categories-from", "--min-area",
                                     "--shard", "--soft-format", "--image", "--display", "--view", "--skip-existing"})
                if (cmd->get_option(name)->count() > 0)
                    throw UsageError(fmt::format("merge: {} is for annotating frames; the shards' records say how "
                                                 "they were annotated",
                                                 name));
            const std::filesystem::path dir = o.output;
            for (const std::string& shard : o.shards)
                if (std::filesystem::weakly_canonical(shard) == std::filesystem::weakly_canonical(dir))
                    throw UsageError(fmt::format("{}: a shard cannot be the joined dataset's folder", shard));
            if (holds_dataset(dir) && !o.overwrite)
                throw UsageError(fmt::format("{}: holds a dataset already; --overwrite replaces it", dir.string()));
            DatasetSpec spec;
            spec.formats = formats;
            spec.rle_counts = o.rle == "counts";
            std::vector<std::filesystem::path> shards(o.shards.begin(), o.shards.end());
            const DatasetSummary summary = merge_datasets(shards, dir, spec, o.input.threads);
            fmt::print("{}: {} images, {} annotations of {} instances in {} categories, from {} shards\n", dir.string(),
                       summary.images, summary.annotations, summary.instances, summary.categories.size(), shards.size());
            return static_cast<int>(kSuccess);
        }
        // --image takes the next word as its layer: a render there was meant as a render.
        if (const std::string layer = o.image.value_or("");
            layer.ends_with(".exr") || layer.ends_with(".EXR") || layer.find('#') != std::string::npos)
            throw UsageError(fmt::format("--image: '{}' is a render, not a colour layer: put --image after the renders, "
                                         "or write --image=LAYER",
                                         layer));
        if (o.renders.empty()) throw UsageError("RENDERS: give the renders to annotate (or 'dataset merge SHARDS...')");
        if (o.output.empty()) throw UsageError("--output is required: the dataset's folder");
        // The whole list is shard 1 of 1.
        const auto [shard_index, shard_count] = o.shard.empty() ? std::pair<std::size_t, std::size_t>{1, 1} : parse_shard(o.shard);
        DatasetRequest request;
        request.type = o.type;
        request.select = o.select;
        request.categories = o.categories;
        request.categories_from_namespace = !o.categories_from.empty();
        request.min_area = o.min_area;
        request.open = o.open;
        request.soft = formats.soft;
        request.soft_format = o.soft_format == "png" ? SoftMaskFormat::Png : SoftMaskFormat::Exr;
        request.image = o.image.has_value();
        request.image_layer = o.image.value_or("");
        request.display = o.display;
        request.view = o.view;
        if (!request.image && (!o.display.empty() || !o.view.empty()))
            throw UsageError("--display and --view are for --image");

        std::optional<DatasetAnnotator> made;
        try {
            made.emplace(request);
        } catch (const Error& e) {
            if (e.code() == "bad-categories") throw UsageError(e);
            if (e.code() == "bad-display") throw UsageError(fmt::format("--image: {}", e.what()));
            throw UsageError(fmt::format("--select: {}", e.reason()));
        }
        const DatasetAnnotator& annotator = *made;
        const std::filesystem::path dir = o.output;
        if (holds_dataset(dir) && !o.overwrite && !o.input.skip_existing)
            throw UsageError(fmt::format("{}: holds a dataset already; --overwrite replaces it, --skip-existing "
                                         "resumes it",
                                         dir.string()));
        const Inputs inputs = resolve_inputs(o.renders, o.input);
        std::vector<std::string> names;
        std::map<std::string, std::string> seen;
        for (const SequenceFrame& frame : inputs.frames) {
            names.push_back(dataset_frame_name(frame.path));
            const auto [at, fresh] = seen.emplace(names.back(), frame.path.string());
            if (!fresh)
                throw UsageError(fmt::format("{} and {} would both be frame '{}' of the dataset, which names frames by "
                                             "their file names",
                                             at->second, frame.path.string(), names.back()));
        }
        // The folders made and every output checked before any frame is read. With --overwrite the
        // old dataset's files stay until the new one is whole (assemble_dataset removes them).
        check_output_path(frame_record_path(dir, "x"));
        if (formats.coco) check_output_path(dir / "instances.json");
        const bool pngs = formats.labels || formats.panoptic || request.image ||
                          (formats.soft && request.soft_format == SoftMaskFormat::Png);
        if (pngs) load_image_plugin(dir / "x.png");  // on this thread, before the workers
        if (formats.soft) check_output_path(dir / "soft" / "x.exr");
        if (request.image) check_output_path(dir / "images" / "x.png");
        if (formats.labels) {
            check_output_path(dir / "labels.json");
            check_output_path(dir / "labels" / "x.png");
        }
        if (formats.panoptic) {
            check_output_path(dir / "panoptic.json");
            check_output_path(dir / "panoptic" / "x.png");
        }
        // A shard's frames: every N-th from the I-th, their ids still their places in the whole list.
        std::vector<std::size_t> mine;
        for (std::size_t i = 0; i < inputs.frames.size(); ++i)
            if (i % shard_count == shard_index - 1) mine.push_back(i);
        std::vector<SequenceFrame> frames;
        for (std::size_t i : mine) frames.push_back(inputs.frames[i]);

        const std::string frame_list = dataset_frame_list(names);
        if (frames.empty()) {  // more shards than frames: this one has none, and that is no failure
            fmt::print("{}: shard {}/{} of {} frames holds none\n", dir.string(), shard_index, shard_count, names.size());
            return static_cast<int>(kSuccess);
        }

        auto batch = run_batch(frames, [&](FrameContext& context) {
            const std::size_t index = mine[context.index];
            const std::string& name = names[index];
            const std::filesystem::path record_path = frame_record_path(dir, name);
            if (o.input.skip_existing && std::filesystem::exists(record_path)) {
                try {
                    const FrameRecord done = read_frame_record(record_path);
                    const std::vector<std::filesystem::path> files = frame_files(dir, done);
                    const bool whole = std::all_of(files.begin(), files.end(), [](const std::filesystem::path& f) {
                        return std::filesystem::is_regular_file(f);
                    });
                    const bool same_render = done.render == context.input.path.string() &&
                                             done.render_stamp == render_stamp(context.input.path);
                    if (same_render && done.settings == annotator.settings() && whole) {
                        context.err(fmt::format("cryptomatte: {}: exists and is complete; skipped (--skip-existing)\n",
                                                record_path.string()));
                        // The renders are listed otherwise this time: the record takes this run's place.
                        if (done.image_id != index + 1 || done.frames != names.size() || done.frame_list != frame_list) {
                            FrameRecord renumbered = done;
                            renumbered.image_id = index + 1;
                            renumbered.frames = names.size();
                            renumbered.frame_list = frame_list;
                            write_frame_record(dir, renumbered);
                        }
                        return;
                    }
                    if (!whole)
                        context.err(fmt::format("cryptomatte: {}: its soft masks or image are missing; annotated again\n",
                                                record_path.string()));
                    else if (done.render == context.input.path.string() && !same_render)
                        context.err(fmt::format("cryptomatte: {}: {} was rendered again since; annotated again\n",
                                                record_path.string(), done.render));
                    else
                        context.err(fmt::format("cryptomatte: {}: made from {} or with other settings; annotated again\n",
                                                record_path.string(), done.render));
                } catch (const Error& e) {
                    context.err(fmt::format("cryptomatte: {}: not resumed ({}); annotated again\n", record_path.string(),
                                            e.reason()));
                }
            }
            const CryptomatteFile file = context.open(o.open);
            Warnings warnings;
            FrameRecord record = annotator.annotate(file, index + 1, context.input.frame, &warnings, context.threads);
            context.warn(warnings);  // --strict: before the record is written
            record.render = context.input.path.string();  // as given
            record.frames = names.size();
            record.frame_list = frame_list;
            annotator.write_frame_files(dir, file, record, context.threads);  // before the record: it says they are whole
            write_frame_record(dir, record);
        }, batch_options(o.input, inputs, "dataset"));  // (the batch's own frames: this shard's)

        // The dataset of the frames that have a record: the bad ones are listed, and the exit
        // code says the dataset is not the whole of what was asked.
        std::vector<DatasetImage> done;
        for (std::size_t i : mine)
            if (std::filesystem::exists(frame_record_path(dir, names[i])) &&
                std::none_of(batch.failures.begin(), batch.failures.end(),
                             [&](const FrameFailure& f) { return f.path == inputs.frames[i].path; }))
                done.push_back({i + 1, names[i]});
        if (done.empty()) {
            fmt::print(stderr, "cryptomatte: error: {}: no frame annotated; nothing written\n", dir.string());
            return static_cast<int>(kFailure);
        }
        DatasetSpec spec;
        spec.formats = formats;
        spec.categories = annotator.declared_categories();
        spec.rle_counts = o.rle == "counts";
        const DatasetSummary summary = assemble_dataset(dir, done, spec, o.input.threads);
        fmt::print("{}: {} images, {} annotations of {} instances in {} categories\n", dir.string(), summary.images,
                   summary.annotations, summary.instances, summary.categories.size());
        if (summary.uncategorised)
            fmt::print("{}: {} instances in no category of {} left out\n", dir.string(), summary.uncategorised,
                       o.categories);
        if (summary.too_small)
            fmt::print("{}: {} instances under --min-area {} left out\n", dir.string(), summary.too_small, o.min_area);
        return batch_exit_code(batch);
    }};
}

}  // namespace cryptomatte::cli
