// Segmentation datasets (cryptomatte/dataset_writer.h) as `cryptomatte.dataset`: annotate one
// frame into a plain dict (its record, the JSON the dataset keeps per frame), and write a
// dataset from such dicts. Any engine can map annotate over frames; write assembles what the
// `cryptomatte dataset` command would, byte for byte.
#include "bindings.h"

#include <cryptomatte/dataset_writer.h>
#include <cryptomatte/sequence.h>

#include <algorithm>
#include <map>

#include <pybind11/eval.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

namespace cryptomatte::python {

void bind_dataset(py::module_& m) {
    py::module_ dataset = m.def_submodule(
        "dataset", "Segmentation datasets for machine learning: COCO instances and label maps (docs/dataset.md).");
    dataset.def(
        "annotate",
        [](const std::filesystem::path& frame_path, std::size_t image_id, const std::string& type,
           const std::string& select, const std::optional<std::filesystem::path>& categories,
           const std::optional<std::string>& categories_from, std::uint64_t min_area, std::optional<int> frame,
           bool allow_half, bool no_manifest, const std::optional<std::string>& soft, const py::object& image,
           const std::string& display, const std::string& view, const std::optional<std::filesystem::path>& out_dir,
           int threads) {
            if (categories_from && *categories_from != "namespace")
                throw py::value_error("categories_from: 'namespace' or None, not '" + *categories_from + "'");
            if (categories && categories_from) throw py::value_error("categories and categories_from: one or the other");
            if (min_area < 1) throw py::value_error("min_area: at least 1");
            if (image_id < 1) throw py::value_error("image_id: at least 1 (1 + the frame's place among the renders)");
            DatasetRequest request;
            request.type = type;
            request.select = select;
            if (categories) request.categories = *categories;
            request.categories_from_namespace = categories_from.has_value();
            request.min_area = min_area;
            request.open.allow_half_ranks = allow_half;
            request.open.load_manifests = !no_manifest;
            if (soft && *soft != "exr" && *soft != "png")
                throw py::value_error("soft: 'exr', 'png' or None, not '" + *soft + "'");
            request.soft = soft.has_value();
            request.soft_format = soft == "png" ? SoftMaskFormat::Png : SoftMaskFormat::Exr;
            // image: None or False (none), True (the beauty), or a colour layer's name.
            if (py::isinstance<py::str>(image)) {
                request.image = true;
                request.image_layer = image.cast<std::string>();
            } else {
                request.image = !image.is_none() && image.cast<bool>();
            }
            request.display = display;
            request.view = view;
            if (!request.image && (!display.empty() || !view.empty()))
                throw py::value_error("display and view are for image");
            if ((request.soft || request.image) && !out_dir)
                throw py::value_error("soft and image are written with the frame: give out_dir, the dataset's folder");
            std::string text;
            Warnings warnings;
            {
                py::gil_scoped_release release;
                const DatasetAnnotator annotator(request);
                OpenOptions open = request.open;
                open.threads = threads;
                const CryptomatteFile file = CryptomatteFile::open(frame_path, open);
                FrameRecord record = annotator.annotate(file, image_id, frame, &warnings, threads);
                if (out_dir) annotator.write_frame_files(*out_dir, file, record, threads);
                text = frame_record_json(record);
            }
            issue_warnings(warnings);
            return py::module_::import("json").attr("loads")(text);
        },
        py::arg("frame_path"), py::kw_only(), py::arg("image_id") = 1, py::arg("type") = "", py::arg("select") = "",
        py::arg("categories") = py::none(), py::arg("categories_from") = py::none(), py::arg("min_area") = 1,
        py::arg("frame") = py::none(), py::arg("allow_half") = false, py::arg("no_manifest") = false,
        py::arg("soft") = py::none(), py::arg("image") = py::none(), py::arg("display") = "", py::arg("view") = "",
        py::arg("out_dir") = py::none(), py::arg("threads") = 0,
        "One frame's annotations as a dict: the record the dataset keeps for it (docs/dataset.md), with its "
        "instances' COCO masks. Deterministic; the GIL is released while it works. `image_id`: 1 + the "
        "frame's place among the renders; `categories`: a category map's path; `categories_from`: 'namespace'. "
        "`soft` ('exr' or 'png') and `image` (True for the beauty, or a colour layer's name; `display`, `view` "
        "its OpenColorIO view) are files of the frame's own, written into `out_dir` (the dataset's folder, which "
        "every worker must see) before the dict is returned; without them nothing is written. "
        "Raises cryptomatte.Error for a bad map (code 'bad-categories'), a bad selection or a bad frame.");
    dataset.def(
        "write",
        [](const py::list& results, const std::filesystem::path& out_dir, const std::string& formats,
           const std::string& rle, bool overwrite, int threads) {
            DatasetSpec spec;
            try {
                spec.formats = parse_dataset_formats(formats);
            } catch (const Error& e) {
                throw py::value_error("formats: " + e.reason());
            }
            if (rle != "string" && rle != "counts") throw py::value_error("rle: 'string' or 'counts'");
            spec.rle_counts = rle == "counts";
            if (results.empty()) throw py::value_error("results: no frames to write");
            const py::object dumps = py::module_::import("json").attr("dumps");
            std::vector<std::string> texts;
            for (const py::handle r : results) texts.push_back(dumps(r).cast<std::string>());
            DatasetSummary summary;
            {
                py::gil_scoped_release release;
                if (holds_dataset(out_dir) && !overwrite)
                    throw Error(out_dir.string(), {}, "holds a dataset already; overwrite=True replaces it");
                const auto where = [](std::size_t i) { return "results[" + std::to_string(i) + "]"; };
                // Every result checked before anything is written.
                std::vector<FrameRecord> records;
                std::vector<std::string> names;
                std::map<std::size_t, std::string> ids;
                for (std::size_t i = 0; i < texts.size(); ++i) {
                    FrameRecord record = parse_frame_record(texts[i], "results[" + std::to_string(i) + "]");
                    if (i && record.settings != records.front().settings)
                        throw Error("results[" + std::to_string(i) + "]", {},
                                    "frame " + record.name + " was annotated with other settings than results[0]");
                    if (std::find(names.begin(), names.end(), record.name) != names.end())
                        throw Error("results[" + std::to_string(i) + "]", {},
                                    "two renders would both be frame '" + record.name +
                                        "' of the dataset, which names frames by their file names");
                    if (!ids.emplace(record.image_id, record.name).second)
                        throw Error("results[" + std::to_string(i) + "]", {},
                                    "frames " + ids[record.image_id] + " and " + record.name + " have the same image id " +
                                        std::to_string(record.image_id));
                    if (spec.formats.soft && record.soft.empty())
                        throw Error(where(i), {},
                                    "frame " + record.name + " has no soft masks: annotate(..., soft='exr', out_dir=...) "
                                    "makes them");
                    for (const std::filesystem::path& file : frame_files(out_dir, record))
                        if (!std::filesystem::is_regular_file(file))
                            throw Error(file.string(), {},
                                        "missing: frame " + record.name + " was annotated with it; annotate it with "
                                        "out_dir=" + out_dir.string());
                    names.push_back(record.name);
                    records.push_back(std::move(record));
                }
                // One run over these frames, in image id order, as the command's.
                std::vector<std::size_t> order(records.size());
                for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
                std::sort(order.begin(), order.end(),
                          [&](std::size_t a, std::size_t b) { return records[a].image_id < records[b].image_id; });
                std::vector<std::string> listed;
                for (std::size_t i : order) listed.push_back(records[i].name);
                const std::string list = dataset_frame_list(listed);
                std::vector<DatasetImage> images;
                for (FrameRecord& record : records) {
                    record.frames = records.size();
                    record.frame_list = list;
                    spec.categories = record.categories;
                    write_frame_record(out_dir, record);
                    images.push_back({record.image_id, record.name});
                }
                summary = assemble_dataset(out_dir, images, spec, threads);
            }
            py::list written;
            for (const std::filesystem::path& p : summary.written) written.append(p.string());
            return py::dict(py::arg("images") = summary.images, py::arg("annotations") = summary.annotations,
                            py::arg("instances") = summary.instances, py::arg("categories") = summary.categories,
                            py::arg("uncategorised") = summary.uncategorised, py::arg("too_small") = summary.too_small,
                            py::arg("written") = written);
        },
        py::arg("results"), py::arg("out_dir"), py::kw_only(), py::arg("formats") = "coco", py::arg("rle") = "string",
        py::arg("overwrite") = false, py::arg("threads") = 0,
        "Writes the dataset of these annotate() results into out_dir, as `cryptomatte dataset` writes it: each "
        "frame's record, then instances.json (coco), the label maps (labels) and panoptic PNGs (panoptic); soft "
        "masks and images are the frames' own, already in out_dir (annotate's out_dir). Returns {'images', 'annotations', "
        "'instances', 'categories', 'uncategorised', 'too_small', 'written'}. Results must come from one set of "
        "settings, with different image ids.");

    dataset.def(
        "frames_of",
        [](const std::string& render, const std::optional<std::string>& frames) {
            std::optional<FrameRange> range;
            if (frames) range = FrameRange::parse(*frames);
            py::list out;
            for (const SequenceFrame& f : sequence_frames(SequencePattern::for_input(render), range))
                out.append(py::make_tuple(f.path.string(), f.frame ? py::object(py::int_(*f.frame)) : py::object(py::none())));
            return out;
        },
        py::arg("render"), py::arg("frames") = py::none(),
        "The frames a render names, as the command reads its RENDERS: [(path, frame)], frame None for a single "
        "file; a sequence pattern (shot.####.exr) gives `frames` (\"1001-1100x2\") or those on disk.");

    // A Dask cluster maps annotate over the frames. Written in Python, since it only hands work to
    // Dask: workers find the function as cryptomatte.dataset._annotate_one, so the submodule is in
    // sys.modules under that name (a worker importing `cryptomatte` registers it again).
    dataset.def("holds_dataset", &holds_dataset, py::arg("out_dir"),
                "Whether the folder holds a dataset's files already (records, JSON, label images, soft masks, "
                "images).");

    py::module_::import("sys").attr("modules")["cryptomatte.dataset"] = dataset;
    py::exec(R"(
def _annotate_one(path, image_id, frame, options):
    from cryptomatte import dataset
    return dataset.annotate(path, image_id=image_id, frame=frame, **options)


def export_dask(renders, out_dir, *, client, frames=None, formats="coco", rle="string", overwrite=False,
                soft_format="exr", **options):
    """Annotates the frames on a dask.distributed client's workers and writes the dataset here: the
    same files as `cryptomatte dataset` over the same RENDERS, byte for byte. `renders`: files or
    sequence patterns (or one), in order, as the command takes them, with `frames` as its --frames;
    each frame's image id is 1 + its place. `options`: annotate()'s (type, select, categories,
    categories_from, min_area, image, ...). With "soft" in `formats` (as `soft_format`) or `image`, the
    workers write those files into out_dir, which they must see at the same path. Workers must reach
    the renders and any category map at the same paths. Returns write()'s summary; a frame that
    fails raises its error."""
    import os
    from cryptomatte import Error
    if holds_dataset(out_dir) and not overwrite:
        raise Error(f"{os.fspath(out_dir)}: holds a dataset already; overwrite=True replaces it")
    if "soft" in options:
        raise ValueError("soft: give formats='...,soft' (and soft_format) to export_dask")
    if "soft" in formats.split(","):
        options["soft"] = soft_format
    if options.get("soft") or options.get("image"):
        options["out_dir"] = os.fspath(out_dir)
    if isinstance(renders, (str, os.PathLike)):
        renders = [renders]
    items = [item for render in renders for item in frames_of(os.fspath(render), frames)]
    if not items:
        raise ValueError("renders: no frames to annotate")
    futures = client.map(_annotate_one, [path for path, _ in items], range(1, len(items) + 1),
                         [frame for _, frame in items], [options] * len(items), pure=False)
    results = client.gather(futures)
    return write(results, out_dir, formats=formats, rle=rle, overwrite=overwrite)
)",
             dataset.attr("__dict__"));
}

}  // namespace cryptomatte::python
