// An opened Cryptomatte EXR, its types, mattes as numpy arrays, picking, and ranks in memory
// (cryptomatte/file.h, matte.h, pick.h, rank_image.h, nodes/preview_node.h).
#include "bindings.h"

#include <cryptomatte/coverage_stats.h>
#include <cryptomatte/file.h>
#include <cryptomatte/manifest_tree.h>
#include <cryptomatte/labels.h>
#include <cryptomatte/matte.h>
#include <cryptomatte/pick.h>
#include <cryptomatte/nodes/preview_node.h>
#include <cryptomatte/rank_image.h>

#include <fmt/format.h>
#include <pybind11/stl/filesystem.h>

#include <vector>

namespace cryptomatte::python {

namespace {

std::vector<std::string> warning_texts(const Warnings& warnings) {
    std::vector<std::string> out;
    for (const Warning& w : warnings) out.push_back(w.message);
    return out;
}

// The IDs a matte list selects in `type`; its errors and warnings name the file and type.
IdSet resolve_for(const CryptomatteFile& file, const CryptomatteType& type, py::handle matte_list) {
    const Location where{file.path().string(), type.name()};
    const MatteList list = matte_list_from_py(matte_list, where);
    Warnings warnings;
    IdSet ids = list.resolve(type.manifest.get(), &warnings, where);
    issue_warnings(warnings);
    return ids;
}

MatteOptions matte_options(bool clamp) {
    MatteOptions options;
    options.clamp = clamp;
    return options;
}

// Type.tree(): one node as a dict, its children nested.
py::dict tree_node_dict(const ManifestTree& tree, TreeIndex at) {
    const TreeNode& node = tree.nodes()[at];
    py::dict out;
    out["label"] = std::string(node.label());
    out["path"] = std::string(node.path);
    out["is_name"] = node.is_name;
    out["hex"] = node.is_name ? py::object(py::str(id_to_hex(node.id))) : py::object(py::none());
    out["names"] = node.names;
    py::list children;
    for (const TreeIndex child : tree.children(at)) children.append(tree_node_dict(tree, child));
    out["children"] = children;
    return out;
}

// Type.stats(): the figures as arrays, one entry per ID.
py::dict stats_dict(const CryptomatteType& type, const CoverageStats& stats) {
    const auto n = static_cast<py::ssize_t>(stats.ids.size());
    py::array_t<std::uint32_t> ids(n);
    py::array_t<std::uint64_t> pixels(n), top(n);
    py::array_t<double> area(n);
    py::array_t<std::int32_t> bbox({n, py::ssize_t{4}});
    py::list names;
    auto id = ids.mutable_unchecked<1>();
    auto px = pixels.mutable_unchecked<1>();
    auto tp = top.mutable_unchecked<1>();
    auto ar = area.mutable_unchecked<1>();
    auto bx = bbox.mutable_unchecked<2>();
    for (py::ssize_t i = 0; i < n; ++i) {
        const IdFigures& f = stats.ids[static_cast<std::size_t>(i)];
        id(i) = f.id;
        px(i) = f.pixels;
        tp(i) = f.top_pixels;
        ar(i) = f.area;
        const int box[4] = {f.box.xmin, f.box.ymin, f.box.xmax, f.box.ymax};
        for (py::ssize_t k = 0; k < 4; ++k) bx(i, k) = box[k];
        const auto named = type.manifest->names_for(f.id);
        names.append(named.empty() ? format_float_id(f.id) : std::string(named.front()));
    }
    py::dict out;
    out["id"] = ids;
    out["name"] = names;
    out["pixels"] = pixels;
    out["area"] = area;
    out["top_pixels"] = top;
    out["bbox"] = bbox;
    return out;
}

// A float32 view of `count` planes of the rank image owned by `owner`.
py::array rank_planes(py::object owner, std::size_t first, std::size_t count) {
    const auto& ranks = owner.cast<const RankImage&>();
    const py::ssize_t h = ranks.window().empty() ? 0 : ranks.window().height();
    const py::ssize_t w = ranks.window().empty() ? 0 : ranks.window().width();
    const py::ssize_t f = sizeof(float);
    float* data = const_cast<float*>(ranks.planes().data()) + first * ranks.plane_size();
    if (count == 1) return py::array_t<float>({h, w}, {w * f, f}, data, owner);
    return py::array_t<float>({static_cast<py::ssize_t>(count), h, w}, {h * w * f, w * f, f}, data, owner);
}

std::size_t checked_rank(const RankImage& ranks, std::size_t r) {
    if (r >= ranks.rank_count())
        throw py::index_error("rank " + std::to_string(r) + " out of range: the image holds " +
                              std::to_string(ranks.rank_count()) + " ranks");
    return r;
}

void check_pixel(const RankImage& ranks, int x, int y) {
    if (!ranks.window().contains(x, y))
        throw py::index_error("pixel (" + std::to_string(x) + ", " + std::to_string(y) +
                              ") is outside the ranks' window");
}

PreviewMode preview_mode(const std::string& mode) {
    if (mode == "colors") return PreviewMode::Colors;
    if (mode == "edges") return PreviewMode::Edges;
    throw py::value_error("preview mode '" + mode + "' is not one of: colors, edges");
}

py::array file_matte(const CryptomatteFile& f, const CryptomatteType& type, py::handle matte_list, bool clamp,
                     const std::optional<BoxTuple>& region, int threads) {
    const IdSet ids = resolve_for(f, type, matte_list);
    const std::optional<Box> box = to_box(region);
    FloatImage image;
    {
        py::gil_scoped_release release;
        image = compute_matte(f, type, ids, matte_options(clamp), box, threads);
    }
    return image_to_array(std::move(image), true);
}

// What a dense result over `region` costs, checked before any decoding.
const char* kDenseWayOut =
    "use File.cropped_mattes (each name over its own box), File.labels (one label map) or a smaller "
    "region";

void check_dense(const Location& where, std::size_t count, const char* what, const Box& region) {
    const double bytes = region.empty() ? 0.0 : 4.0 * static_cast<double>(count) * region.width() * region.height();
    check_dense_budget(where, fmt::format("{} {} of {}x{}", count, what, region.empty() ? 0 : region.width(),
                                          region.empty() ? 0 : region.height()),
                       bytes, kDenseWayOut);
}

// The ID sets of `matte_lists`, or one per manifest name (in manifest order) when None.
std::vector<IdSet> sets_for(const CryptomatteFile& f, const CryptomatteType& type, py::handle matte_lists) {
    std::vector<IdSet> sets;
    if (matte_lists.is_none()) {
        if (type.manifest)
            for (const ManifestEntry& e : type.manifest->entries()) sets.push_back(IdSet{e.id});
        return sets;
    }
    if (py::isinstance<py::str>(matte_lists))
        throw py::type_error("matte_lists: expected a list of matte lists, not a str; wrap it in a list");
    for (py::handle list : py::iter(matte_lists)) sets.push_back(resolve_for(f, type, list));
    return sets;
}

py::dict label_entry(const CryptomatteType& type, std::size_t k, const LabelMap::Label& label) {
    py::dict d;
    d["label"] = k + 1;
    d["id"] = id_to_float(label.id);
    d["hex"] = id_to_hex(label.id);
    py::list names;
    if (type.manifest)
        for (std::string_view n : type.manifest->names_for(label.id)) names.append(py::str(n.data(), n.size()));
    d["names"] = names;
    d["pixels"] = label.pixels;
    d["coverage"] = label.coverage;
    return d;
}

// The Type object for `t`, owned by (and knowing) its File.
py::object type_object(const CryptomatteType& t, py::object file) {
    py::object type = py::cast(&t, py::return_value_policy::reference_internal, file);
    type.attr("_file") = file;
    return type;
}

const char* kRegionDoc =
    " `region` is (xmin, ymin, xmax, ymax) in display coordinates (default: the display "
    "window); pixels outside the data window are 0. threads=0 uses every core.";

}  // namespace

void bind_file(py::module_& m) {
    // dynamic_attr: each Type keeps its File as _file, for Type.matte().
    py::class_<CryptomatteType>(m, "Type", py::dynamic_attr(),
                                "One Cryptomatte type of a file: its metadata, rank channels (in the "
                                "layers {name}00, {name}01, ...), windows and manifest.")
        .def_property_readonly("name", &CryptomatteType::name)
        .def_property_readonly("key", [](const CryptomatteType& t) { return t.metadata.key; },
                               "The metadata key, e.g. '2ae4678' in cryptomatte/2ae4678/name.")
        .def_property_readonly("hash", [](const CryptomatteType& t) { return t.metadata.hash; })
        .def_property_readonly("conversion", [](const CryptomatteType& t) { return t.metadata.conversion; })
        .def_property_readonly("rank_count", &CryptomatteType::rank_count)
        .def_property_readonly("rank_layers", [](const CryptomatteType& t) { return t.layout.rank_layers; },
                               "The EXR layers holding the ranks, as found, e.g. ['CryptoObject00', "
                               "'CryptoObject01'].")
        .def_property_readonly("layers", [](const CryptomatteType& t) { return t.layout.rank_layers; },
                               "The same as rank_layers, the older name.")
        .def_property_readonly(
            "rank_channels",
            [](const CryptomatteType& t) {
                py::list out;
                for (const Rank& r : t.layout.ranks) out.append(py::make_tuple(r.id.name, r.coverage.name));
                return out;
            },
            "(ID channel, coverage channel) of each rank, rank 0 first.")
        .def_property_readonly("has_half_ranks", [](const CryptomatteType& t) { return t.layout.has_half_ranks; })
        .def_property_readonly("compression", [](const CryptomatteType& t) { return t.compression; })
        .def_property_readonly("data_window", [](const CryptomatteType& t) { return to_tuple(t.data_window); },
                               "(xmin, ymin, xmax, ymax), inclusive.")
        .def_property_readonly("display_window",
                               [](const CryptomatteType& t) { return to_tuple(t.display_window); },
                               "(xmin, ymin, xmax, ymax), inclusive.")
        .def_property_readonly(
            "manifest", [](const CryptomatteType& t) { return t.manifest.get(); }, py::return_value_policy::reference_internal,
            "The Manifest (empty when there is none).")
        .def_property_readonly("manifest_source",
                               [](const CryptomatteType& t) { return std::string(to_string(t.manifest_source)); },
                               "'embedded', 'sidecar' or 'none'.")
        .def_property_readonly(
            "sidecar_path",
            [](const CryptomatteType& t) -> std::optional<std::string> {
                if (t.manifest_source != ManifestSource::Sidecar) return std::nullopt;
                return t.sidecar_path.string();
            },
            "The resolved sidecar manifest path, or None.")
        .def_property_readonly("usable", &CryptomatteType::usable)
        .def_property_readonly("problem", [](const CryptomatteType& t) { return t.problem; },
                               "Why the type cannot be decoded; '' when it can.")
        .def_property_readonly("warnings", [](const CryptomatteType& t) { return warning_texts(t.warnings); },
                               "Warnings about this type (repaired manifest, ...), as text.")
        .def(
            "matte",
            [](py::object self, py::object matte_list, bool clamp, std::optional<BoxTuple> region, int threads) {
                const auto& file = self.attr("_file").cast<const CryptomatteFile&>();
                // By key: the same type, with its problem raised when it is unusable.
                const CryptomatteType& type = file.type(self.cast<const CryptomatteType&>().metadata.key);
                return file_matte(file, type, matte_list, clamp, region, threads);
            },
            py::arg("matte_list"), py::arg("clamp") = false, py::arg("region") = py::none(), py::arg("threads") = 0,
            "The matte of a selection in this type, as File.matte(type.name, matte_list).")
        .def(
            "tree",
            [](const CryptomatteType& t, const std::string& separators) {
                const ManifestTree tree(*t.manifest, separators);
                return tree_node_dict(tree, 0);
            },
            py::arg("separators") = "/:",
            "The manifest's names as a tree by namespace, split before each separator: the root as a "
            "dict {'label', 'path', 'is_name', 'hex' (None unless a name), 'names' (in its subtree), "
            "'children': [...]}, children in byte order of their labels. A name that is also a parent "
            "('/a' beside '/a/b') is one node. As `cryptomatte names --tree`.")
        .def(
            "stats",
            [](py::object self, std::optional<BoxTuple> region, int threads) {
                const auto& file = self.attr("_file").cast<const CryptomatteFile&>();
                const CryptomatteType& type = file.type(self.cast<const CryptomatteType&>().metadata.key);
                CoverageStats stats;
                {
                    py::gil_scoped_release release;
                    stats = coverage_stats(file, type, to_box(region), threads);
                }
                return stats_dict(type, stats);
            },
            py::arg("region") = py::none(), py::arg("threads") = 0,
            "What the frame holds of each ID, from one pass over the ranks: a dict of arrays, one entry "
            "per ID some pixel holds, by ID: 'id' (uint32 bits), 'name' (list of str: the manifest's "
            "name, '<float>' when it has none), 'pixels' (uint64: pixels holding it), 'area' (float64: "
            "its coverage summed, the sum of its matte), 'top_pixels' (uint64: pixels where it is the "
            "top rank, by coverage summed over its ranks) and 'bbox' (int32 (n, 4): xmin, ymin, xmax, "
            "ymax, inclusive). `region` (xmin, ymin, xmax, ymax) defaults to the display window.")
        .def("__repr__", [](const CryptomatteType& t) {
            return "<cryptomatte.Type '" + t.name() + "': " + std::to_string(t.rank_count()) + " ranks, " +
                   std::to_string(t.manifest->size()) + " names>";
        });

    py::class_<RankImage>(m, "RankImage",
                          "The ranks of one type in memory, for keying the same pixels many "
                          "times. ids(r) and coverages(r) are float32 views (h, w) over "
                          "`window` (the data window), rank 0 first.")
        .def_property_readonly("window", [](const RankImage& r) { return to_tuple(r.window()); },
                               "The pixels held: (xmin, ymin, xmax, ymax), display coordinates.")
        .def_property_readonly("display_window", [](const RankImage& r) { return to_tuple(r.display_window()); })
        .def_property_readonly("rank_count", [](const RankImage& r) { return r.rank_count(); })
        .def(
            "ids",
            [](py::object self, std::size_t r) {
                return rank_planes(self, 2 * checked_rank(self.cast<const RankImage&>(), r), 1);
            },
            py::arg("rank"), "The float IDs of one rank, a (h, w) view.")
        .def(
            "coverages",
            [](py::object self, std::size_t r) {
                return rank_planes(self, 2 * checked_rank(self.cast<const RankImage&>(), r) + 1, 1);
            },
            py::arg("rank"), "The coverages of one rank, a (h, w) view.")
        .def_property_readonly(
            "planes",
            [](py::object self) {
                return rank_planes(self, 0, 2 * self.cast<const RankImage&>().rank_count());
            },
            "Every plane, (2 * rank_count, h, w): ID of rank r in plane 2r, coverage in 2r + 1.")
        .def(
            "id_at",
            [](const RankImage& ranks, int x, int y, std::size_t r) {
                check_pixel(ranks, x, y);
                return id_to_float(ranks.id_at(x, y, checked_rank(ranks, r)));
            },
            py::arg("x"), py::arg("y"), py::arg("rank"), "The float ID of rank r at (x, y), display coordinates.")
        .def(
            "coverage_at",
            [](const RankImage& ranks, int x, int y, std::size_t r) {
                check_pixel(ranks, x, y);
                return ranks.coverage_at(x, y, checked_rank(ranks, r));
            },
            py::arg("x"), py::arg("y"), py::arg("rank"))
        .def(
            "matte",
            [](const RankImage& ranks, py::object ids, bool clamp, std::optional<BoxTuple> region, int threads) {
                const std::vector<IdSet> sets{id_set_from_py(ids)};
                const std::optional<Box> box = to_box(region);
                FloatImage image;
                {
                    py::gil_scoped_release release;
                    image = compute_mattes(ranks, sets, matte_options(clamp), {}, box, threads);
                }
                return image_to_array(std::move(image), true);
            },
            py::arg("ids"), py::arg("clamp") = false, py::arg("region") = py::none(), py::arg("threads") = 0,
            (std::string("The matte of a set of IDs (hex strings, floats or bits, e.g. from "
                         "MatteList.resolve), float32 (h, w).") + kRegionDoc)
                .c_str())
        .def(
            "mattes",
            [](const RankImage& ranks, py::iterable id_sets, bool clamp, std::optional<BoxTuple> region, int threads) {
                std::vector<IdSet> sets;
                for (py::handle s : id_sets) sets.push_back(id_set_from_py(s));
                const std::optional<Box> box = to_box(region);
                check_dense({}, sets.size(), "mattes", box.value_or(ranks.display_window()));
                FloatImage image;
                {
                    py::gil_scoped_release release;
                    image = compute_mattes(ranks, sets, matte_options(clamp), {}, box, threads);
                }
                return image_to_array(std::move(image), false);
            },
            py::arg("id_sets"), py::arg("clamp") = false, py::arg("region") = py::none(), py::arg("threads") = 0,
            (std::string("One matte per set of IDs in one pass, float32 (n, h, w).") + kRegionDoc).c_str())
        .def(
            "preview",
            [](const RankImage& ranks, const std::string& mode, py::object highlight, std::optional<BoxTuple> region,
               int threads) {
                const PreviewMode preview = preview_mode(mode);
                std::optional<IdSet> selected;
                if (!highlight.is_none()) selected = id_set_from_py(highlight);
                const std::optional<Box> box = to_box(region);
                FloatImage image;
                {
                    py::gil_scoped_release release;
                    image = compute_preview(ranks, preview, selected ? &*selected : nullptr, box, threads);
                }
                return image_to_array(std::move(image), false);
            },
            py::arg("mode") = "colors", py::arg("highlight") = py::none(), py::arg("region") = py::none(),
            py::arg("threads") = 0,
            "The keyable colour image in the Nuke palette, float32 (3, h, w) for R, G, B; mode "
            "'colors' or 'edges'; `highlight` IDs show yellow.")
        .def("__repr__", [](const RankImage& r) {
            return "<cryptomatte.RankImage: " + std::to_string(r.rank_count()) + " ranks, " +
                   std::to_string(r.window().empty() ? 0 : r.window().width()) + "x" +
                   std::to_string(r.window().empty() ? 0 : r.window().height()) + ">";
        });

    auto open_file = [](const std::filesystem::path& path, bool allow_half, bool load_manifests) {
        OpenOptions options;
        options.allow_half_ranks = allow_half;
        options.load_manifests = load_manifests;
        CryptomatteFile file = [&] {
            py::gil_scoped_release release;
            return CryptomatteFile::open(path, options);
        }();
        // As the CLI: decoding half ranks anyway is said out loud.
        Warnings half;
        for (const CryptomatteType& t : file.types())
            for (const Warning& w : t.warnings)
                if (w.code == "half-ranks") half.push_back(w);
        issue_warnings(half);
        return file;
    };
    const char* open_doc =
        "Opens a Cryptomatte EXR: reads the headers and manifests of every type in every part; "
        "pixels are read on demand. allow_half decodes half-float ranks anyway (IDs may not "
        "match); load_manifests=False ignores manifests (names are hashed). Raises "
        "cryptomatte.Error('<path>: no such file') and the like.";

    py::class_<CryptomatteFile>(m, "File", "An opened Cryptomatte EXR. Create with cryptomatte.open(path).")
        .def_static("open", open_file, py::arg("path"), py::arg("allow_half") = false,
                    py::arg("load_manifests") = true, open_doc)
        .def_property_readonly("path", [](const CryptomatteFile& f) { return f.path().string(); })
        .def_property_readonly("part_count", &CryptomatteFile::part_count)
        .def_property_readonly("warnings", [](const CryptomatteFile& f) { return warning_texts(f.warnings()); },
                               "File-level warnings, as text.")
        .def_property_readonly(
            "types",
            [](py::object self) {
                py::list out;
                for (const CryptomatteType& t : self.cast<const CryptomatteFile&>().types())
                    out.append(type_object(t, self));
                return out;
            },
            "Every Cryptomatte type, in key order, usable or not.")
        .def(
            "type",
            [](py::object self, const std::string& name) {
                return type_object(self.cast<const CryptomatteFile&>().type(name), self);
            },
            py::arg("name") = "",
            "The type named `name`, or the only type when `name` is ''. Raises cryptomatte.Error "
            "listing the types otherwise, or with the type's problem when it is unusable.")
        .def(
            "matte",
            [](const CryptomatteFile& f, py::object type_name, py::object matte_list, bool clamp,
               std::optional<BoxTuple> region, int threads) {
                // matte(matte_list) on a file with one type, as the CLI leaves out -l.
                if (matte_list.is_none()) return file_matte(f, f.type(""), type_name, clamp, region, threads);
                if (!py::isinstance<py::str>(type_name))
                    throw py::type_error("type: expected the type's name (str), got " +
                                         py::str(py::type::of(type_name).attr("__name__")).cast<std::string>());
                return file_matte(f, f.type(type_name.cast<std::string>()), matte_list, clamp, region, threads);
            },
            py::arg("type"), py::arg("matte_list") = py::none(), py::arg("clamp") = false, py::arg("region") = py::none(),
            py::arg("threads") = 0,
            (std::string("The matte of a selection, float32 (height, width) over the display window, "
                         "top row first: matte(type, matte_list), or matte(matte_list) on a file with one "
                         "type. `type` is the type's name ('' when there is one), `matte_list` "
                         "matte-list text, a MatteList or entries. Only the type's rank channels are "
                         "decoded, streamed on every core.") + kRegionDoc)
                .c_str())
        .def(
            "mattes",
            [](const CryptomatteFile& f, const std::string& type_name, py::iterable matte_lists, bool clamp,
               std::optional<BoxTuple> region, int threads) {
                const CryptomatteType& type = f.type(type_name);
                std::vector<IdSet> sets;
                for (py::handle list : matte_lists) sets.push_back(resolve_for(f, type, list));
                const std::optional<Box> box = to_box(region);
                check_dense({f.path().string(), type.name()}, sets.size(), "mattes",
                            box.value_or(type.display_window));
                FloatImage image;
                {
                    py::gil_scoped_release release;
                    image = compute_mattes(f, type, sets, matte_options(clamp), {}, box, threads);
                }
                return image_to_array(std::move(image), false);
            },
            py::arg("type"), py::arg("matte_lists"), py::arg("clamp") = false, py::arg("region") = py::none(),
            py::arg("threads") = 0,
            (std::string("One matte per matte list, computed in a single pass: float32 (n, height, "
                         "width).") + kRegionDoc)
                .c_str())
        .def(
            "pick",
            [](const CryptomatteFile& f, const std::string& type_name, int x, int y, bool nuke) {
                const CryptomatteType& type = f.type(type_name);
                if (nuke) y = nuke_to_display_y(type.display_window, y);
                PickResult result;
                {
                    py::gil_scoped_release release;
                    result = pick(f, type, x, y);
                }
                py::list out;
                for (const RankSample& s : result.ranks) {
                    py::dict d;
                    d["rank"] = s.rank;
                    d["id"] = id_to_float(s.id);
                    d["hex"] = id_to_hex(s.id);
                    d["coverage"] = s.coverage;
                    d["names"] = s.names;
                    out.append(d);
                }
                return out;
            },
            py::arg("type"), py::arg("x"), py::arg("y"), py::arg("nuke") = false,
            "Every rank at one pixel, reading one row: a list of dicts {rank, id (float), hex, "
            "coverage, names}, empty outside the data window. (x, y) are display coordinates, y "
            "down; with nuke=True y counts from the bottom, as in Nuke.")
        .def(
            "ranks",
            [](const CryptomatteFile& f, const std::string& type_name, std::optional<BoxTuple> region, int threads) {
                const CryptomatteType& type = f.type(type_name);
                const std::optional<Box> box = to_box(region);
                check_dense({f.path().string(), type.name()}, 2 * type.rank_count(), "rank planes",
                            box.value_or(type.display_window).intersect(type.data_window));
                py::gil_scoped_release release;
                return read_ranks(f, type, box, threads);
            },
            py::arg("type") = "", py::arg("region") = py::none(), py::arg("threads") = 0,
            "Decodes the type's ranks over `region` (default the display window), clipped to "
            "the data window, into a RankImage.")
        .def(
            "cropped_mattes",
            [](const CryptomatteFile& f, const std::string& type_name, py::object matte_lists, bool clamp,
               std::optional<BoxTuple> region, int threads) {
                const CryptomatteType& type = f.type(type_name);
                const std::vector<IdSet> sets = sets_for(f, type, matte_lists);
                const std::optional<Box> box = to_box(region);
                std::vector<FloatImage> mattes;
                {
                    py::gil_scoped_release release;
                    const std::vector<Box> boxes = matte_boxes(f, type, sets, box, threads);
                    double bytes = 0;
                    for (const Box& b : boxes)
                        if (!b.empty()) bytes += 4.0 * b.width() * b.height();
                    check_dense_budget({f.path().string(), type.name()},
                                       fmt::format("the boxes of {} mattes", sets.size()), bytes,
                                       "split the matte lists into batches, or pass a smaller region");
                    mattes = compute_cropped_mattes(f, type, sets, boxes, matte_options(clamp), {}, box, threads);
                }
                py::list out;
                for (FloatImage& m : mattes) {
                    const py::object window = m.window.empty() ? py::object(py::none()) : py::cast(to_tuple(m.window));
                    out.append(py::make_tuple(window, image_to_array(std::move(m), true)));
                }
                return out;
            },
            py::arg("type") = "", py::arg("matte_lists") = py::none(), py::arg("clamp") = false,
            py::arg("region") = py::none(), py::arg("threads") = 0,
            (std::string("One matte per matte list (default: per manifest name, in manifest order), each over "
                         "its own bounding box: a list of (box, array) with box (xmin, ymin, xmax, ymax) in "
                         "display coordinates and array float32 (h, w) over it; (None, (0, 0) array) for a "
                         "matte with no coverage. Memory is what the mattes cover; the pixels are those of "
                         "mattes().") + kRegionDoc)
                .c_str())
        .def(
            "labels",
            [](const CryptomatteFile& f, const std::string& type_name, py::object matte_list,
               std::optional<BoxTuple> region, int threads) {
                const CryptomatteType& type = f.type(type_name);
                std::optional<IdSet> selected;
                if (!matte_list.is_none()) selected = resolve_for(f, type, matte_list);
                const std::optional<Box> box = to_box(region);
                check_dense({f.path().string(), type.name()}, 1, "label map", box.value_or(type.display_window));
                auto map = std::make_unique<LabelMap>();
                {
                    py::gil_scoped_release release;
                    *map = compute_labels(f, type, selected ? &*selected : nullptr, box, threads);
                }
                py::list table;
                for (std::size_t k = 0; k < map->table.size(); ++k) table.append(label_entry(type, k, map->table[k]));
                const py::ssize_t h = map->window.empty() ? 0 : map->window.height();
                const py::ssize_t w = map->window.empty() ? 0 : map->window.width();
                const py::ssize_t u = sizeof(std::uint32_t);
                std::uint32_t* data = map->labels.data();
                py::capsule owner(map.release(), [](void* p) { delete static_cast<LabelMap*>(p); });
                return py::make_tuple(py::array_t<std::uint32_t>({h, w}, {w * u, u}, data, owner), table);
            },
            py::arg("type") = "", py::arg("matte_list") = py::none(), py::arg("region") = py::none(),
            py::arg("threads") = 0,
            (std::string("The dominant-ID label map: (labels, table). labels is uint32 (h, w), 0 where the "
                         "background wins, else k for table[k - 1]. Each pixel goes to the ID with the largest "
                         "coverage summed over its ranks (never rank 0 alone: Blender's ranks are unsorted), "
                         "the background competing as ID 0 with 1 - the others' coverage; ties go to the "
                         "smaller ID. table is a list of {label, id, hex, names, pixels, coverage} in "
                         "ascending ID. With `matte_list`, only its IDs are labelled; the others still win "
                         "their pixels, which stay 0.") + kRegionDoc)
                .c_str())
        .def("__repr__", [](const CryptomatteFile& f) {
            return "<cryptomatte.File '" + f.path().string() + "': " + std::to_string(f.types().size()) + " types>";
        });

    m.def("open", open_file, py::arg("path"), py::arg("allow_half") = false, py::arg("load_manifests") = true,
          open_doc);
    m.def("set_dense_budget_mb", &set_dense_budget_mb, py::arg("megabytes"),
          "The largest result File.mattes, File.ranks, File.cropped_mattes and RankImage.mattes return, "
          "in MB (default 4096, or CRYPTOMATTE_DENSE_BUDGET_MB at import). Over it they raise "
          "cryptomatte.Error saying what to call instead, before decoding anything.");
    m.def("dense_budget_mb", [] { return static_cast<double>(dense_budget_bytes()) / (1024.0 * 1024.0); },
          "The current dense budget, in MB.");
}

}  // namespace cryptomatte::python
