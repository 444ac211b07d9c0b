#include <cryptomatte/dataset_writer.h>
#include <cryptomatte/frame.h>
#include <cryptomatte/image_io.h>
#include <cryptomatte/matte.h>
#include <cryptomatte/parallel.h>
#include <cryptomatte/rank_image.h>

#include "atomic_write.h"
#include "exr_layouts.h"
#include "oiio_plugin.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdlib>
#include <cmath>
#include <limits>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

namespace cryptomatte {

namespace fs = std::filesystem;
using RecordJson = nlohmann::ordered_json;  // unity builds: a name no other file uses

namespace {

constexpr int kRecordVersion = 3;
constexpr std::size_t kMostLabels = 65535;  // 16-bit PNGs, 0 unlabelled

// A name of its own, so that --overwrite never takes a folder a person made.
fs::path records_dir(const fs::path& dir) { return dir / "cryptomatte-frames"; }
fs::path labels_dir(const fs::path& dir) { return dir / "labels"; }
fs::path panoptic_dir(const fs::path& dir) { return dir / "panoptic"; }
fs::path soft_dir(const fs::path& dir) { return dir / "soft"; }
fs::path images_dir(const fs::path& dir) { return dir / "images"; }

// A soft mask's file (or part) is named by the instance's ID: unique in a frame, and a file name
// whatever the name is. The dataset's copies are published by the assembly, hard links to the
// frame's own, staged beside its record (frame_files), so the dataset before a run stays whole
// until the new one is.
fs::path soft_exr_path(const fs::path& dir, std::string_view name) { return soft_dir(dir) / (std::string(name) + ".exr"); }
fs::path soft_png_path(const fs::path& dir, std::string_view name, Id id) {
    return soft_dir(dir) / std::string(name) / (id_to_hex(id) + ".png");
}
fs::path image_path(const fs::path& dir, std::string_view name) { return images_dir(dir) / (std::string(name) + ".png"); }
constexpr std::string_view kStagedSoftExr = ".soft.exr", kStagedSoftPngs = ".soft", kStagedImage = ".image.png";
fs::path staged_soft_exr(const fs::path& dir, std::string_view name) {
    return records_dir(dir) / (std::string(name) + std::string(kStagedSoftExr));
}
fs::path staged_soft_png(const fs::path& dir, std::string_view name, Id id) {
    return records_dir(dir) / (std::string(name) + std::string(kStagedSoftPngs)) / (id_to_hex(id) + ".png");
}
fs::path staged_image(const fs::path& dir, std::string_view name) {
    return records_dir(dir) / (std::string(name) + std::string(kStagedImage));
}

// Each of a record's files: where it is staged, and where the dataset publishes it.
std::vector<std::pair<fs::path, fs::path>> frame_file_pairs(const fs::path& dir, const FrameRecord& record) {
    std::vector<std::pair<fs::path, fs::path>> files;
    // A frame without instances has no soft masks to write: EXR has no file of no parts.
    if (record.soft == "exr" && !record.annotations.instances.empty())
        files.emplace_back(staged_soft_exr(dir, record.name), soft_exr_path(dir, record.name));
    if (record.soft == "png")
        for (const DatasetInstance& i : record.annotations.instances)
            files.emplace_back(staged_soft_png(dir, record.name, i.id), soft_png_path(dir, record.name, i.id));
    if (record.image) files.emplace_back(staged_image(dir, record.name), image_path(dir, record.name));
    return files;
}

// `target` holding what `source` holds: a hard link where the file system makes one, else a copy.
void link_or_copy(const fs::path& source, const fs::path& target) {
    std::error_code ec;
    fs::remove(target, ec);
    fs::create_hard_link(source, target, ec);
    if (ec) fs::copy_file(source, target, fs::copy_options::overwrite_existing);
}

// The soft masks' format as records and settings name it (FrameRecord::soft): "" for none.
std::string soft_format_name(const DatasetRequest& request) {
    return !request.soft ? "" : request.soft_format == SoftMaskFormat::Exr ? "exr" : "png";
}

// A box in display coordinates as COCO's [x, y, w, h] from the display window's corner.
RecordJson coco_box(const Box& box, const Box& display) {
    if (box.empty()) return RecordJson::array({0, 0, 0, 0});
    return RecordJson::array({box.xmin - display.xmin, box.ymin - display.ymin, box.width(), box.height()});
}

// Each pixel of the instances' masks set to `value(instance)` in a plane of the frame, row-major.
template <typename Value>
void paint(const FrameAnnotations& a, float* plane, Value&& value) {
    const std::size_t h = std::size_t(a.height), w = std::size_t(a.width);
    for (const DatasetInstance& i : a.instances) {
        const float v = value(i);
        std::size_t at = 0;
        for (std::size_t r = 0; r < i.mask.counts.size(); ++r) {
            const std::size_t end = at + i.mask.counts[r];
            if (r % 2 == 1)
                for (std::size_t p = at; p < end; ++p) plane[(p % h) * w + p / h] = v;
            at = end;
        }
    }
}

// COCO's files begin so: their info, then the images.
constexpr std::string_view kJsonHead =
    "{\"info\": {\"description\":\"from Cryptomatte renders, by cryptomatte dataset\"},\n\"images\": [";

// An image of COCO's files: the frame, its size and where it came from.
RecordJson image_entry(const DatasetImage& image, const FrameRecord& record) {
    RecordJson entry = {{"id", image.id},
                        {"file_name", record.name + ".png"},
                        {"width", record.annotations.width},
                        {"height", record.annotations.height},
                        {"render", record.render}};
    if (record.frame) entry["frame"] = *record.frame;
    return entry;
}

// Written whole or not at all.
void write_json_file(const fs::path& path, const std::function<void(std::ostream&)>& write) {
    check_output_path(path);
    detail::AtomicOutput output(path);
    output.write([&](const fs::path& temporary) {
        std::ofstream out(temporary, std::ios::binary);
        write(out);
        out.close();
        if (!out) throw Error(path.string(), {}, "cannot write the file");
    });
}

Error bad_record(const fs::path& path, const std::string& reason) {
    return Error(path.string(), {}, "dataset frame record: " + reason, "bad-record");
}

// A record's instance as the assembly needs it: the runs parsed again.
struct RecordInstance {
    Id id;
    std::string name;
    std::string category;
    std::vector<std::uint32_t> counts;
};

}  // namespace

namespace {

// Every file of a dataset in `dir`: its records, label images and JSON files.
std::vector<fs::path> dataset_files(const fs::path& dir) {
    std::vector<fs::path> files;
    std::error_code ec;
    for (const fs::path& p : {dir / "instances.json", dir / "labels.json", dir / "panoptic.json"})
        if (fs::exists(p, ec)) files.push_back(p);
    const auto add = [&](const fs::path& folder, std::initializer_list<std::string_view> endings) {
        if (!fs::is_directory(folder, ec)) return;
        for (const fs::directory_entry& e : fs::directory_iterator(folder, ec)) {
            const std::string name = e.path().filename().string();
            for (std::string_view ending : endings)
                if (name.size() > ending.size() && name.ends_with(ending)) files.push_back(e.path());
        }
    };
    add(records_dir(dir), {".json"});
    // A record's staged files are the dataset's once it has a record: not before (annotate()
    // writes them first), so they never make a folder hold a dataset.
    const auto has_record = [&](const std::string& name) { return fs::exists(frame_record_path(dir, name), ec); };
    if (fs::is_directory(records_dir(dir), ec))
        for (const fs::directory_entry& e : fs::directory_iterator(records_dir(dir), ec)) {
            const std::string name = e.path().filename().string();
            for (std::string_view ending : {kStagedSoftExr, kStagedImage})
                if (name.size() > ending.size() && name.ends_with(ending) &&
                    has_record(name.substr(0, name.size() - ending.size())))
                    files.push_back(e.path());
            if (e.is_directory(ec) && name.size() > kStagedSoftPngs.size() && name.ends_with(kStagedSoftPngs) &&
                has_record(name.substr(0, name.size() - kStagedSoftPngs.size())))
                for (const fs::directory_entry& f : fs::directory_iterator(e.path(), ec))
                    if (f.path().extension() == ".png") files.push_back(f.path());
        }
    add(labels_dir(dir), {".instances.png", ".categories.png"});
    // panoptic/NAME.png is the dataset's only when NAME has a record: other PNGs there are not.
    if (fs::is_directory(panoptic_dir(dir), ec))
        for (const fs::directory_entry& e : fs::directory_iterator(panoptic_dir(dir), ec))
            if (e.path().extension() == ".png" && fs::exists(frame_record_path(dir, e.path().stem().string()), ec))
                files.push_back(e.path());
    // So are soft/NAME.exr, soft/NAME/*.png and images/NAME.png.
    if (fs::is_directory(soft_dir(dir), ec))
        for (const fs::directory_entry& e : fs::directory_iterator(soft_dir(dir), ec)) {
            if (e.path().extension() == ".exr" && has_record(e.path().stem().string())) files.push_back(e.path());
            if (e.is_directory(ec) && has_record(e.path().filename().string()))
                for (const fs::directory_entry& f : fs::directory_iterator(e.path(), ec))
                    if (f.path().extension() == ".png") files.push_back(f.path());
        }
    if (fs::is_directory(images_dir(dir), ec))
        for (const fs::directory_entry& e : fs::directory_iterator(images_dir(dir), ec))
            if (e.path().extension() == ".png" && has_record(e.path().stem().string())) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    return files;
}

}  // namespace

DatasetFormats parse_dataset_formats(std::string_view text) {
    DatasetFormats formats{false, false, false, false};
    std::size_t start = 0;
    while (start <= text.size()) {
        const std::size_t comma = std::min(text.find(',', start), text.size());
        const std::string_view name = text.substr(start, comma - start);
        if (name == "coco")
            formats.coco = true;
        else if (name == "labels")
            formats.labels = true;
        else if (name == "panoptic")
            formats.panoptic = true;
        else if (name == "soft")
            formats.soft = true;
        else
            throw Error({}, {},
                        fmt::format("'{}' is not a format: coco, labels, panoptic or soft, comma-separated", name),
                        "bad-formats");
        start = comma + 1;
    }
    return formats;
}

std::string dataset_frame_list(const std::vector<std::string>& names) {
    std::string joined;
    for (const std::string& n : names) joined += n + '\n';
    return fmt::format("{}:{}", names.size(), id_to_hex(id_from_name(joined)));
}

std::string dataset_frame_name(const fs::path& render) {
    std::string name = render.filename().string();
    if (name.size() > 4 && (name.ends_with(".exr") || name.ends_with(".EXR"))) name.resize(name.size() - 4);
    return name;
}

DatasetAnnotator::DatasetAnnotator(DatasetRequest request) : request_(std::move(request)) {
    std::string map_text;
    if (!request_.categories.empty()) {
        categories_ = CategoryMap::read_json(request_.categories);
        std::ifstream in(request_.categories, std::ios::binary);
        map_text.assign(std::istreambuf_iterator<char>(in), {});
    }
    if (request_.categories_from_namespace) categories_ = CategoryMap::by_namespace();
    if (!request_.select.empty()) selection_ = MatteList::parse(request_.select);
    declared_ = categories_.declared();
    std::string colour;
    if (request_.image) {
        // $OCIO is the user's choice: one that does not load is refused, never passed over.
        auto transform = std::make_shared<DisplayTransform>(DisplayTransform::create());
        if (const char* env = std::getenv("OCIO"); env && *env && transform->config_path() != fs::path(env)) {
            std::string why = transform->notes().empty() ? "not used" : transform->notes().front();
            if (why.starts_with(std::string(env) + ": ")) why.erase(0, std::string(env).size() + 2);
            throw Error(env, {}, "$OCIO: " + why, "bad-display");
        }
        if (!request_.display.empty() || !request_.view.empty()) {
            const std::string display = request_.display.empty() ? transform->display() : request_.display;
            const std::vector<std::string> views = transform->views(display);
            const std::string view = !request_.view.empty() ? request_.view : views.empty() ? "" : views.front();
            if (std::find(views.begin(), views.end(), view) == views.end()) {
                std::string known;
                for (const std::string& d : transform->displays())
                    for (const std::string& v : transform->views(d)) known += (known.empty() ? "" : ", ") + d + " / " + v;
                throw Error(transform->config_path().string(), {},
                            fmt::format("{} has no display / view {} / {}; it has {}", transform->description(),
                                        display, view, known),
                            "bad-display");
            }
            try {
                transform->set_display_view(display, view);
            } catch (const Error& e) {
                throw Error(e.file(), {}, e.reason(), "bad-display");
            }
        }
        // The config by its text too: two configs of one name are not one transform.
        std::string config_text;
        if (transform->uses_ocio()) {
            std::ifstream in(transform->config_path(), std::ios::binary);
            config_text.assign(std::istreambuf_iterator<char>(in), {});
        }
        colour = fmt::format("{} ({}, {})", transform->description(), fs::absolute(transform->config_path()).string(),
                             id_to_hex(id_from_name(config_text)));
        display_ = std::move(transform);
    }
    settings_ = RecordJson{{"type", request_.type},
                           {"select", request_.select},
                           {"categories", map_text},
                           {"categories_from", request_.categories_from_namespace ? "namespace" : ""},
                           {"min_area", request_.min_area},
                           {"allow_half", request_.open.allow_half_ranks},
                           {"no_manifest", !request_.open.load_manifests},
                           {"soft", soft_format_name(request_)},
                           {"image", request_.image ? (request_.image_layer.empty() ? "beauty" : "layer " + request_.image_layer) : ""},
                           {"colour", colour}}
                    .dump();
}

FrameRecord DatasetAnnotator::annotate(const CryptomatteFile& file, std::size_t image_id, std::optional<int> frame,
                                       Warnings* warnings, int threads) const {
    const CryptomatteType& type = file.type(request_.type);
    if (warnings) {
        warnings->insert(warnings->end(), file.warnings().begin(), file.warnings().end());
        warnings->insert(warnings->end(), type.warnings.begin(), type.warnings.end());
    }
    // Half ranks decoded as asked: refused when their IDs are lost.
    if (request_.open.allow_half_ranks) check_half_ids(file, type, threads);
    std::optional<IdSet> selected;
    if (selection_) selected = selection_->resolve(type.manifest.get(), warnings, {file.path().string(), type.name()});
    AnnotateOptions options;
    options.selected = selected ? &*selected : nullptr;
    options.categories = &categories_;
    options.min_area = request_.min_area;
    FrameRecord record;
    record.image_id = image_id;
    record.name = dataset_frame_name(file.path());
    record.render = file.path().string();
    record.render_stamp = render_stamp(file.path());
    record.frame = frame;
    record.settings = settings_;
    record.categories = declared_;
    record.annotations = annotate_frame(file, type, options, threads);
    return record;
}

FrameRecord DatasetAnnotator::annotate(const fs::path& render, std::size_t image_id, std::optional<int> frame,
                                       Warnings* warnings, int threads) const {
    OpenOptions open = request_.open;
    open.threads = threads;
    return annotate(CryptomatteFile::open(render, open), image_id, frame, warnings, threads);
}

void DatasetAnnotator::write_frame_files(const fs::path& dir, const CryptomatteFile& file, FrameRecord& record,
                                         int threads) const {
    if (!writes_frame_files()) return;
    const CryptomatteType& type = file.type(request_.type);
    FrameAnnotations& a = record.annotations;
    // The image's colour layer, found before any work: a frame without it writes nothing.
    std::optional<ColourLayer> layer;
    if (request_.image) {
        const std::vector<ColourLayer> layers = colour_layers(image_channel_names(file));
        if (request_.image_layer.empty())
            layer = find_beauty(layers);
        else
            for (const ColourLayer& l : layers)
                if (!layer && (l.label() == request_.image_layer || l.name == request_.image_layer)) layer = l;
        if (!layer) {
            std::string names;
            for (const ColourLayer& l : layers) names += (names.empty() ? "" : ", ") + l.label();
            throw Error(file.path().string(), {},
                        fmt::format("--image: {}; its colour layers: {}",
                                    request_.image_layer.empty() ? "no beauty to write"
                                                                 : "no colour layer " + request_.image_layer,
                                    names.empty() ? "none" : names));
        }
    }

    // Every file of the frame a temporary until all are whole.
    detail::OutputGroup group;
    std::vector<fs::path> paths;
    const auto add = [&](const fs::path& path) {
        check_output_path(path);
        group.add(path);
        paths.push_back(path);
        return group.temporary(paths.size() - 1);
    };
    const bool exr = request_.soft_format == SoftMaskFormat::Exr;
    std::vector<fs::path> soft_files, image_file;
    if (request_.soft && exr && !a.instances.empty()) soft_files.push_back(add(staged_soft_exr(dir, record.name)));
    if (request_.soft && !exr)
        for (const DatasetInstance& i : a.instances) soft_files.push_back(add(staged_soft_png(dir, record.name, i.id)));
    if (request_.image) image_file.push_back(add(staged_image(dir, record.name)));

    // The soft masks and the image side by side: a PNG's compression is one thread's work.
    const auto soft_masks = [&] {
        std::vector<IdSet> sets;
        for (const DatasetInstance& i : a.instances) sets.push_back(IdSet{i.id});
        std::vector<FloatImage> softs = compute_cropped_mattes(
            file, type, sets, {}, std::vector<std::string>(sets.size(), "A"), std::nullopt, threads);
        for (std::size_t k = 0; k < softs.size(); ++k) a.instances[k].coverage_box = softs[k].window;
        if (exr) {
            if (softs.empty()) return;
            std::vector<std::string> parts;
            for (std::size_t k = 0; k < softs.size(); ++k) {
                parts.push_back(id_to_hex(a.instances[k].id));
                softs[k].metadata["instance"] = a.instances[k].name;
                softs[k].metadata["category"] = a.instances[k].category;
            }
            write_exr_parts(soft_files.front(), softs, parts, {}, threads);
            return;
        }
        parallel_for(0, int(softs.size()), threads, [&](int from, int to) {
            for (int k = from; k < to; ++k) {
                // A PNG has no empty image: an instance without coverage is one pixel of 0.
                FloatImage& soft = softs[std::size_t(k)];
                if (soft.window.empty()) soft = FloatImage(Box{0, 0, 0, 0}, Box{0, 0, 0, 0}, {"A"});
                soft.display_window = soft.window;  // the PNG is the box; instances.json says where it is
                write_image(soft_files[std::size_t(k)], soft, {}, 1);
            }
        }, 1);
    };
    const auto display_image = [&] {
        const FloatImage channels = read_image_channels(file, {layer->rgb.begin(), layer->rgb.end()}, threads);
        FloatImage image = to_display_rgb(channels, layer->rgb, *display_, threads);
        image.metadata[CRYPTOMATTE_PNG_BITS_KEY] = "8";
        // OpenCV's default level: libpng's 6 costs half as long again for files a quarter smaller,
        // and the compression is one thread's work.
        image.metadata[CRYPTOMATTE_PNG_COMPRESSION_KEY] = "3";
        write_image(image_file.front(), image, {}, threads);
    };
    std::vector<std::function<void()>> tasks;
    if (request_.soft) tasks.emplace_back(soft_masks);
    if (request_.image) tasks.emplace_back(display_image);
    if (!paths.empty()) group.write([&] {
        parallel_chunks(0, int(tasks.size()), 1, threads, [&](int from, int to, int) {
            for (int t = from; t < to; ++t) tasks[std::size_t(t)]();
        });
    });
    record.soft = soft_format_name(request_);
    record.image = request_.image;
}

std::vector<fs::path> frame_files(const fs::path& dir, const FrameRecord& record) {
    std::vector<fs::path> files;
    for (const auto& [staged, published] : frame_file_pairs(dir, record)) files.push_back(staged);
    return files;
}

std::string render_stamp(const fs::path& render) {
    std::error_code size_error, time_error;
    const std::uintmax_t size = fs::file_size(render, size_error);
    const fs::file_time_type time = fs::last_write_time(render, time_error);
    if (size_error || time_error) return {};
    return fmt::format("{} bytes, modified {}", size, time.time_since_epoch().count());
}

fs::path frame_record_path(const fs::path& dir, std::string_view name) {
    return records_dir(dir) / (std::string(name) + ".json");
}

std::string frame_record_json(const FrameRecord& record) {
    RecordJson instances = RecordJson::array();
    for (const DatasetInstance& i : record.annotations.instances) {
        instances.push_back({{"id", id_to_hex(i.id)},
                             {"name", i.name},
                             {"category", i.category},
                             // JSON has no inf or NaN (a broken render's): null, read back as NaN.
                             {"coverage", std::isfinite(i.coverage) ? RecordJson(i.coverage) : RecordJson(nullptr)},
                             {"counts", coco_rle_string(i.mask.counts)}});
        if (!record.soft.empty() && !i.coverage_box.empty())
            instances.back()["coverage_box"] = {i.coverage_box.xmin, i.coverage_box.ymin, i.coverage_box.xmax,
                                                i.coverage_box.ymax};
    }
    const RecordJson j = {{"version", kRecordVersion},
                    {"image_id", record.image_id},
                    {"name", record.name},
                    {"render", record.render},
                    {"render_stamp", record.render_stamp},
                    {"frame", record.frame ? RecordJson(*record.frame) : RecordJson(nullptr)},
                    {"settings", record.settings},
                    {"categories", record.categories},
                    {"frames", record.frames},
                    {"frame_list", record.frame_list},
                    {"width", record.annotations.width},
                    {"height", record.annotations.height},
                    {"uncategorised", record.annotations.uncategorised},
                    {"too_small", record.annotations.too_small},
                    {"display_window", {record.annotations.display.xmin, record.annotations.display.ymin}},
                    {"soft", record.soft},
                    {"image", record.image},
                    {"instances", std::move(instances)}};
    return j.dump() + "\n";
}

void write_frame_record(const fs::path& dir, const FrameRecord& record) {
    const std::string text = frame_record_json(record);
    write_json_file(frame_record_path(dir, record.name), [&](std::ostream& out) { out << text; });
}

FrameRecord read_frame_record(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw bad_record(path, "cannot be read");
    std::stringstream text;
    text << in.rdbuf();
    FrameRecord record = parse_frame_record(text.str(), path);
    if (record.name + ".json" != path.filename().string())
        throw bad_record(path, fmt::format("it is the record of '{}', not of its file's name", record.name));
    return record;
}

FrameRecord parse_frame_record(std::string_view text, const fs::path& path) {
    FrameRecord record;
    try {
        const RecordJson j = RecordJson::parse(text);
        if (j.at("version").get<int>() != kRecordVersion)
            throw bad_record(path, fmt::format("version {}, not {}", j.at("version").dump(), kRecordVersion));
        record.name = j.at("name").get<std::string>();
        // It names files in the dataset's folders: a file name, never a path.
        if (record.name.empty() || record.name == "." || record.name == ".." ||
            record.name.find('/') != std::string::npos || record.name.find('\0') != std::string::npos)
            throw bad_record(path, fmt::format("'{}' is not a frame's name", record.name));
        record.settings = j.at("settings").get<std::string>();
        record.image_id = j.at("image_id").get<std::size_t>();
        record.categories = j.at("categories").get<std::vector<std::string>>();
        record.frames = j.at("frames").get<std::size_t>();
        record.frame_list = j.at("frame_list").get<std::string>();
        record.render = j.at("render").get<std::string>();
        record.render_stamp = j.at("render_stamp").get<std::string>();
        if (!j.at("frame").is_null()) record.frame = j.at("frame").get<int>();
        FrameAnnotations& a = record.annotations;
        a.width = j.at("width").get<int>();
        a.height = j.at("height").get<int>();
        a.uncategorised = j.at("uncategorised").get<std::size_t>();
        a.too_small = j.at("too_small").get<std::size_t>();
        const auto origin = j.at("display_window").get<std::array<int, 2>>();
        a.display = Box{origin[0], origin[1], origin[0] + a.width - 1, origin[1] + a.height - 1};
        record.soft = j.at("soft").get<std::string>();
        if (record.soft != "" && record.soft != "exr" && record.soft != "png")
            throw bad_record(path, fmt::format("soft masks '{}', not exr or png", record.soft));
        record.image = j.at("image").get<bool>();
        const Location where{path.string(), ""};
        for (const RecordJson& i : j.at("instances")) {
            DatasetInstance instance;
            const auto id = parse_hex32(i.at("id").get<std::string>());
            if (!id) throw bad_record(path, fmt::format("an instance's id {} is not 8 hex digits", i.at("id").dump()));
            instance.id = *id;
            instance.name = i.at("name").get<std::string>();
            instance.category = i.at("category").get<std::string>();
            instance.coverage = i.at("coverage").is_null() ? std::numeric_limits<double>::quiet_NaN()
                                                           : i.at("coverage").get<double>();
            instance.mask = {a.height, a.width, parse_coco_rle_string(i.at("counts").get<std::string>(), where)};
            if (i.contains("coverage_box")) {
                const auto box = i.at("coverage_box").get<std::array<int, 4>>();
                instance.coverage_box = Box{box[0], box[1], box[2], box[3]};
            }
            std::uint64_t total = 0;
            for (std::uint32_t c : instance.mask.counts) total += c;
            if (total != std::uint64_t(a.width) * std::uint64_t(a.height))
                throw bad_record(path, fmt::format("the runs of {} cover {} pixels, not {}x{}", instance.name, total,
                                                   a.width, a.height));
            a.instances.push_back(std::move(instance));
        }
    } catch (const RecordJson::exception& e) {
        throw bad_record(path, e.what());
    }
    return record;
}

DatasetSummary assemble_dataset(const fs::path& dir, const std::vector<DatasetImage>& images_asked,
                                const DatasetSpec& spec, int threads) {
    DatasetSummary summary;
    std::vector<DatasetImage> images = images_asked;
    std::sort(images.begin(), images.end(), [](const DatasetImage& a, const DatasetImage& b) { return a.id < b.id; });
    for (std::size_t i = 1; i < images.size(); ++i)
        if (images[i].id == images[i - 1].id)
            throw Error(dir.string(), {}, fmt::format("frames {} and {} have the same image id {}", images[i - 1].name,
                                                      images[i].name, images[i].id));
    // First pass: every instance and category, one record at a time.
    std::map<std::pair<Id, std::string>, std::string> instances;  // (ID, name) -> category
    std::set<std::string> found;
    for (const DatasetImage& image : images) {
        const FrameRecord record = read_frame_record(frame_record_path(dir, image.name));
        summary.uncategorised += record.annotations.uncategorised;
        summary.too_small += record.annotations.too_small;
        summary.annotations += record.annotations.instances.size();
        for (const DatasetInstance& i : record.annotations.instances) {
            instances.emplace(std::pair{i.id, i.name}, i.category);
            found.insert(i.category);
        }
    }
    summary.categories = spec.categories;
    for (const std::string& c : found)
        if (std::find(spec.categories.begin(), spec.categories.end(), c) == spec.categories.end())
            summary.categories.push_back(c);
    std::map<std::string, std::size_t> category_id;
    for (std::size_t c = 0; c < summary.categories.size(); ++c) category_id[summary.categories[c]] = c + 1;
    std::map<std::pair<Id, std::string>, std::size_t> instance_index;
    for (const auto& [key, category] : instances) instance_index.emplace(key, instance_index.size() + 1);
    summary.instances = instances.size();
    summary.images = images.size();
    if ((spec.formats.labels || spec.formats.panoptic) &&
        (instances.size() > kMostLabels || summary.categories.size() > kMostLabels))
        throw Error(dir.string(), {},
                    fmt::format("{}: {} instances and {} categories, more than 16-bit indices hold ({})",
                                spec.formats.labels ? "labels" : "panoptic", instances.size(),
                                summary.categories.size(), kMostLabels),
                    "too-many-labels");

    // Then every file, each a temporary until all are whole.
    detail::OutputGroup group;
    const auto add = [&](const fs::path& path) {
        check_output_path(path);
        group.add(path);
        summary.written.push_back(path);
        return group.temporary(summary.written.size() - 1);
    };
    group.write([&] {
        // Each frame's own files, published with the rest: soft masks when asked for, images always.
        for (const DatasetImage& image : images) {
            const FrameRecord record = read_frame_record(frame_record_path(dir, image.name));
            for (const auto& [staged, published] : frame_file_pairs(dir, record)) {
                const bool is_image = published.parent_path() == images_dir(dir);
                if (!is_image && !spec.formats.soft) continue;
                link_or_copy(staged, add(published));
            }
        }
        // Per frame, its label and panoptic PNGs side by side (each a thread's compression), the
        // panoptic JSON streamed as it goes.
        std::ofstream panoptic;
        fs::path panoptic_json;
        if (spec.formats.panoptic) {
            panoptic_json = add(dir / "panoptic.json");
            panoptic.open(panoptic_json, std::ios::binary);
            panoptic << kJsonHead;
        }
        if (spec.formats.labels || spec.formats.panoptic)
            for (std::size_t n = 0; n < images.size(); ++n) {
                const FrameRecord record = read_frame_record(frame_record_path(dir, images[n].name));
                const FrameAnnotations& a = record.annotations;
                const Box window{0, 0, a.width - 1, a.height - 1};
                std::vector<std::pair<fs::path, FloatImage>> pngs;
                if (spec.formats.labels) {
                    FloatImage instance_map(window, window, {"Y"});
                    FloatImage category_map(window, window, {"Y"});
                    // k / 65535 is written to 16 bits as exactly k.
                    paint(a, instance_map.plane(0), [&](const DatasetInstance& i) {
                        return float(instance_index.at({i.id, i.name})) / float(kMostLabels);
                    });
                    paint(a, category_map.plane(0), [&](const DatasetInstance& i) {
                        return float(category_id.at(instances.at({i.id, i.name}))) / float(kMostLabels);
                    });
                    pngs.emplace_back(add(labels_dir(dir) / (record.name + ".instances.png")), std::move(instance_map));
                    pngs.emplace_back(add(labels_dir(dir) / (record.name + ".categories.png")), std::move(category_map));
                }
                if (spec.formats.panoptic) {
                    // Segment ids are the instances' label indices: one per instance of the dataset,
                    // under 2^24, the same in every frame; a pixel has one, so segments never overlap.
                    FloatImage png(window, window, {"R", "G", "B"});
                    png.metadata[CRYPTOMATTE_PNG_BITS_KEY] = "8";
                    for (int c = 0; c < 3; ++c)
                        paint(a, png.plane(std::size_t(c)), [&](const DatasetInstance& i) {
                            return float((instance_index.at({i.id, i.name}) >> (8 * c)) & 0xff) / 255.0f;
                        });
                    pngs.emplace_back(add(panoptic_dir(dir) / (record.name + ".png")), std::move(png));
                    panoptic << (n ? ",\n" : "\n") << image_entry(images[n], record).dump();
                }
                parallel_chunks(0, int(pngs.size()), 1, threads, [&](int from, int to, int) {
                    for (int k = from; k < to; ++k)
                        write_image(pngs[std::size_t(k)].first, pngs[std::size_t(k)].second, {}, 1);
                });
            }
        if (spec.formats.labels) {
            RecordJson table = RecordJson::array();
            for (const auto& [key, index] : instance_index)
                table.push_back({{"index", index},
                                 {"name", key.second},
                                 {"category", instances.at(key)},
                                 {"category_index", category_id.at(instances.at(key))},
                                 {"cryptomatte_id", id_to_hex(key.first)}});
            RecordJson categories = RecordJson::array();
            for (std::size_t c = 0; c < summary.categories.size(); ++c)
                categories.push_back({{"index", c + 1}, {"name", summary.categories[c]}});
            const RecordJson labels = {{"instances", std::move(table)}, {"categories", std::move(categories)}};
            const fs::path temporary = add(dir / "labels.json");
            detail::write_text(temporary, labels.dump(1) + "\n");
        }
        if (spec.formats.panoptic) {
            // The segments read from the records again, one at a time, so memory stays flat.
            panoptic << "\n],\n\"annotations\": [";
            for (std::size_t n = 0; n < images.size(); ++n) {
                const FrameRecord record = read_frame_record(frame_record_path(dir, images[n].name));
                RecordJson segments = RecordJson::array();
                for (const DatasetInstance& i : record.annotations.instances) {
                    const std::array<std::uint32_t, 4> box = i.mask.bbox();
                    segments.push_back({{"id", instance_index.at({i.id, i.name})},
                                        {"category_id", category_id.at(instances.at({i.id, i.name}))},
                                        {"area", i.mask.area()},
                                        {"bbox", {box[0], box[1], box[2], box[3]}},
                                        {"iscrowd", 0},
                                        {"name", i.name},
                                        {"cryptomatte_id", id_to_hex(i.id)}});
                }
                const RecordJson annotation = {{"image_id", images[n].id},
                                               {"file_name", record.name + ".png"},
                                               {"segments_info", std::move(segments)}};
                panoptic << (n ? ",\n" : "\n") << annotation.dump();
            }
            RecordJson categories = RecordJson::array();
            for (std::size_t c = 0; c < summary.categories.size(); ++c)
                categories.push_back({{"id", c + 1}, {"name", summary.categories[c]}, {"supercategory", ""}, {"isthing", 1}});
            panoptic << "\n],\n\"categories\": " << categories.dump() << "}\n";
            panoptic.close();
            if (!panoptic) throw Error(panoptic_json.string(), {}, "cannot write the file");
        }
        if (spec.formats.coco) {
            const fs::path temporary = add(dir / "instances.json");
            std::ofstream out(temporary, std::ios::binary);
            out << kJsonHead;
            for (std::size_t n = 0; n < images.size(); ++n) {
                const FrameRecord record = read_frame_record(frame_record_path(dir, images[n].name));
                out << (n ? ",\n" : "\n") << image_entry(images[n], record).dump();
            }
            out << "\n],\n\"annotations\": [";
            std::size_t annotation_id = 0;
            for (const DatasetImage& image : images) {
                const FrameRecord record = read_frame_record(frame_record_path(dir, image.name));
                for (const DatasetInstance& i : record.annotations.instances) {
                    const std::array<std::uint32_t, 4> box = i.mask.bbox();
                    RecordJson segmentation = {{"size", {record.annotations.height, record.annotations.width}}};
                    if (spec.rle_counts)
                        segmentation["counts"] = i.mask.counts;
                    else
                        segmentation["counts"] = coco_rle_string(i.mask.counts);
                    RecordJson annotation = {
                        {"id", ++annotation_id},
                        {"image_id", image.id},
                        {"category_id", category_id.at(instances.at({i.id, i.name}))},
                        {"segmentation", std::move(segmentation)},
                        {"area", i.mask.area()},
                        {"bbox", {box[0], box[1], box[2], box[3]}},
                        {"iscrowd", 0},
                        {"name", i.name},
                        {"cryptomatte_id", id_to_hex(i.id)},
                        // Its ID's bits: the same in every frame and every run.
                        {"instance_id", std::uint32_t(i.id)},
                        {"coverage", std::isfinite(i.coverage) ? RecordJson(i.coverage) : RecordJson(nullptr)}};
                    if (spec.formats.soft && !record.soft.empty()) {
                        const fs::path file = (record.soft == "exr" ? soft_exr_path(fs::path(), record.name)
                                                                    : soft_png_path(fs::path(), record.name, i.id));
                        annotation["soft_mask"] = {{"file", file.generic_string()},
                                                   {"bbox", coco_box(i.coverage_box, record.annotations.display)}};
                        if (record.soft == "exr") annotation["soft_mask"]["part"] = id_to_hex(i.id);
                    }
                    out << (annotation_id > 1 ? ",\n" : "\n") << annotation.dump();
                }
            }
            RecordJson categories = RecordJson::array();
            for (std::size_t c = 0; c < summary.categories.size(); ++c)
                categories.push_back({{"id", c + 1}, {"name", summary.categories[c]}, {"supercategory", ""}});
            out << "\n],\n\"categories\": " << categories.dump() << "}\n";
            out.close();
            if (!out) throw Error(temporary.string(), {}, "cannot write the file");
        }
    });
    // What is no longer part of the dataset goes: other frames' records and label images, and
    // formats not asked for this time.
    std::set<fs::path> keep(summary.written.begin(), summary.written.end());
    for (const DatasetImage& image : images) {
        keep.insert(frame_record_path(dir, image.name));
        for (const fs::path& p : frame_files(dir, read_frame_record(frame_record_path(dir, image.name)))) keep.insert(p);
    }
    std::set<fs::path> folders;
    for (const fs::path& p : dataset_files(dir))
        if (!keep.count(p)) {
            std::error_code ec;
            fs::remove(p, ec);
            if (p.parent_path().parent_path() == soft_dir(dir)) folders.insert(p.parent_path());
        }
    for (const fs::path& folder : folders) {
        std::error_code ec;
        fs::remove(folder, ec);  // a frame's soft PNGs' folder, once empty
    }
    return summary;
}

std::vector<std::string> frame_record_names(const fs::path& dir) {
    std::vector<std::string> names;
    std::error_code ec;
    for (const fs::directory_entry& e : fs::directory_iterator(records_dir(dir), ec)) {
        const std::string file = e.path().filename().string();
        // Not the hidden temporaries of records being written (".NAME.tmpPID-N.json").
        const bool temporary = file.front() == '.' && file.find(".tmp") != std::string::npos;
        if (file.size() > 5 && file.ends_with(".json") && !temporary) names.push_back(file.substr(0, file.size() - 5));
    }
    if (ec) throw Error(dir.string(), {}, fmt::format("not a dataset: {} cannot be read ({})", records_dir(dir).string(),
                                                      ec.message()));
    std::sort(names.begin(), names.end());
    return names;
}

DatasetSummary merge_datasets(const std::vector<fs::path>& shards, const fs::path& dir, DatasetSpec spec, int threads) {
    // Everything checked before anything is written.
    std::vector<FrameRecord> records;
    std::map<std::string, fs::path> from;  // name -> the shard that holds it
    std::map<std::size_t, std::string> ids;  // image id -> name
    std::vector<DatasetImage> images;
    for (const fs::path& shard : shards) {
        // A shard of no frames (more shards than frames) holds no records, and is no error.
        for (const std::string& name : frame_record_names(shard)) {
            FrameRecord record = read_frame_record(frame_record_path(shard, name));
            const auto [at, fresh] = from.emplace(name, shard);
            if (!fresh)
                throw Error(shard.string(), {},
                            fmt::format("frame {} is in {} too: shards are shares of one run's frames", name,
                                        at->second.string()));
            if (!records.empty()) {
                const FrameRecord& first = records.front();
                const std::string& first_shard = from.at(first.name).string();
                if (record.settings != first.settings || record.categories != first.categories)
                    throw Error(shard.string(), {},
                                fmt::format("frame {} was annotated with other settings than frame {} of {}", name,
                                            first.name, first_shard));
                if (record.frames != first.frames || record.frame_list != first.frame_list)
                    throw Error(shard.string(), {},
                                fmt::format("frame {} is of another list of renders than frame {} of {}", name,
                                            first.name, first_shard));
            }
            const auto [id_at, new_id] = ids.emplace(record.image_id, name);
            if (!new_id)
                throw Error(shard.string(), {},
                            fmt::format("frames {} and {} have the same image id {}", id_at->second, name,
                                        record.image_id));
            images.push_back({record.image_id, name});
            records.push_back(std::move(record));
        }
    }
    if (records.empty()) throw Error(shards.empty() ? dir.string() : shards.front().string(), {},
                                     "not a dataset: no frame records in any shard");
    std::vector<std::size_t> missing;
    for (std::size_t id = 1; id <= records.front().frames; ++id)
        if (!ids.count(id)) missing.push_back(id);
    if (!missing.empty()) {
        std::string list;
        for (std::size_t i = 0; i < missing.size() && i < 10; ++i) list += (i ? ", " : "") + std::to_string(missing[i]);
        throw Error(dir.string(), {},
                    fmt::format("the shards hold {} of the run's {} frames; missing image ids {}{} (a shard left out, "
                                "cut short, or frames that failed)",
                                records.size(), records.front().frames, list, missing.size() > 10 ? ", ..." : ""),
                    "incomplete");
    }
    for (const FrameRecord& record : records) {
        if (spec.formats.soft && record.soft.empty())
            throw Error(from.at(record.name).string(), {},
                        fmt::format("frame {} has no soft masks: they are made with the records (dataset --formats "
                                    "soft), never by a merge",
                                    record.name));
    }
    for (const FrameRecord& record : records)
        for (const fs::path& file : frame_files(from.at(record.name), record))
            if (!fs::is_regular_file(file))
                throw Error(file.string(), {}, fmt::format("missing: the record of frame {} says it was written",
                                                           record.name));
    spec.categories = records.front().categories;
    // Each frame's files, then its record, as a run writes them.
    for (const FrameRecord& record : records) {
        const std::vector<fs::path> sources = frame_files(from.at(record.name), record);
        const std::vector<fs::path> targets = frame_files(dir, record);
        detail::OutputGroup group;
        for (const fs::path& target : targets) {
            check_output_path(target);
            group.add(target);
        }
        if (!targets.empty())
            group.write([&] {
                for (std::size_t k = 0; k < sources.size(); ++k) link_or_copy(sources[k], group.temporary(k));
            });
        write_frame_record(dir, record);
    }
    return assemble_dataset(dir, images, spec, threads);
}

bool holds_dataset(const fs::path& dir) { return !dataset_files(dir).empty(); }

}  // namespace cryptomatte
