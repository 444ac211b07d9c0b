// Segmentation datasets (cryptomatte/dataset_writer.h) as `cryptomatte.dataset`: annotate one
// frame into a plain dict (its record, the JSON the dataset keeps per frame), and write a
// dataset from such dicts. Any engine can map annotate over frames; write assembles what the
// `cryptomatte dataset` command would, byte for byte.
#include "bindings.h"

#include <cryptomatte/dataset_writer.h>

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
           bool allow_half, bool no_manifest, int threads) {
            if (categories_from && *categories_from != "namespace")
                throw py::value_error("categories_from: 'namespace' or None, not '" + *categories_from + "'");
            if (min_area < 1) throw py::value_error("min_area: at least 1");
            DatasetRequest request;
            request.type = type;
            request.select = select;
            if (categories) request.categories = *categories;
            request.categories_from_namespace = categories_from.has_value();
            request.min_area = min_area;
            request.open.allow_half_ranks = allow_half;
            request.open.load_manifests = !no_manifest;
            std::string text;
            Warnings warnings;
            {
                py::gil_scoped_release release;
                const DatasetAnnotator annotator(request);
                text = frame_record_json(annotator.annotate(frame_path, image_id, frame, &warnings, threads));
            }
            issue_warnings(warnings);
            return py::module_::import("json").attr("loads")(text);
        },
        py::arg("frame_path"), py::kw_only(), py::arg("image_id") = 1, py::arg("type") = "", py::arg("select") = "",
        py::arg("categories") = py::none(), py::arg("categories_from") = py::none(), py::arg("min_area") = 1,
        py::arg("frame") = py::none(), py::arg("allow_half") = false, py::arg("no_manifest") = false,
        py::arg("threads") = 0,
        "One frame's annotations as a dict: the record the dataset keeps for it (docs/dataset.md), with its "
        "instances' COCO masks. Pure and deterministic; the GIL is released while it works. `image_id`: 1 + the "
        "frame's place among the renders; `categories`: a category map's path; `categories_from`: 'namespace'. "
        "Raises cryptomatte.Error for a bad map (code 'bad-categories'), a bad selection or a bad frame.");
    dataset.def(
        "write",
        [](const py::list& results, const std::filesystem::path& out_dir, const std::string& formats,
           const std::string& rle, bool overwrite, int threads) {
            DatasetSpec spec;
            spec.formats = {false, false};
            for (const std::string& f : {std::string("coco"), std::string("labels")})
                if (("," + formats + ",").find("," + f + ",") != std::string::npos) (f == "coco" ? spec.formats.coco : spec.formats.labels) = true;
            if (!spec.formats.coco && !spec.formats.labels) throw py::value_error("formats: 'coco', 'labels' or 'coco,labels'");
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
                std::vector<DatasetImage> images;
                std::string settings;
                for (std::size_t i = 0; i < texts.size(); ++i) {
                    const FrameRecord record = parse_frame_record(texts[i], out_dir);
                    if (i == 0) settings = record.settings;
                    if (record.settings != settings)
                        throw Error(out_dir.string(), {},
                                    "frame " + record.name + " was annotated with other settings than the first");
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
        "frame's record, then instances.json (coco) and the label maps (labels). Returns {'images', 'annotations', "
        "'instances', 'categories', 'uncategorised', 'too_small', 'written'}. Results must come from one set of "
        "settings, with different image ids.");
}

}  // namespace cryptomatte::python
