// What flows between nodes: an image with named channels and metadata plus the Cryptomatte
// types decoded into memory (cryptomatte/frame.h, image_io.h, writer.h).
#include "bindings.h"

#include <cryptomatte/frame.h>
#include <cryptomatte/image_io.h>
#include <cryptomatte/writer.h>

#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <map>
#include <memory>
#include <vector>

namespace cryptomatte::python {

namespace {

// A live view of an image's string attributes; keeps its Frame alive.
struct MetadataView {
    std::map<std::string, std::string>* map;
    std::vector<std::string> keys() const {
        std::vector<std::string> out;
        for (const auto& [key, value] : *map) out.push_back(key);
        return out;
    }
};

std::string shape_text(py::ssize_t h, py::ssize_t w) { return "(" + std::to_string(h) + ", " + std::to_string(w) + ")"; }

bool matches(const Box& box, py::ssize_t h, py::ssize_t w) {
    return !box.empty() && box.height() == h && box.width() == w;
}

// A copy of one channel over the display window; 0 outside the image's window.
py::array channel_array(const Frame& frame, const std::string& name) {
    const FloatImage& image = frame.image;
    const auto c = image.find_channel(name);
    if (!c) {
        std::string names;
        for (const std::string& n : image.channels) names += (names.empty() ? "" : ", ") + n;
        throw py::key_error("no channel '" + name + "' (channels: " + names + ")");
    }
    FloatImage one(image.window, image.display_window, {name});
    std::copy_n(image.plane(*c), image.plane_size(), one.plane(0));
    const Box display = frame.display_window();
    if (!display.empty() && !(one.window == display)) one = one.cropped(display);
    return image_to_array(std::move(one), true);
}

// Sets (or adds) a channel from a (h, w) array shaped like the display window or like the
// image's window. An image without channels takes the display window, or (0, 0, w-1, h-1)
// when there is none.
void set_channel(Frame& frame, const std::string& name, py::object value) {
    const FloatArray array = as_float_2d(value, "set_channel");
    const py::ssize_t h = array.shape(0), w = array.shape(1);
    FloatImage& image = frame.image;
    const Box display = frame.display_window();
    if (image.channels.empty()) {
        Box window = display;
        if (display.empty()) window = Box{0, 0, static_cast<int>(w) - 1, static_cast<int>(h) - 1};
        if (!matches(window, h, w))
            throw py::value_error("set_channel: the array is " + shape_text(h, w) + " but the display window is " +
                                  shape_text(display.height(), display.width()));
        auto metadata = std::move(image.metadata);
        image = FloatImage(window, window, {});
        image.metadata = std::move(metadata);
    } else if (!matches(image.window, h, w)) {
        if (!matches(display, h, w))
            throw py::value_error("set_channel: the array is " + shape_text(h, w) + " but the display window is " +
                                  shape_text(display.height(), display.width()) + " and the image window " +
                                  shape_text(image.window.height(), image.window.width()));
        image = image.cropped(display);
    }
    std::copy_n(array.data(), image.plane_size(), image.channel(name));
}

Frame frame_from_arrays(py::dict arrays, std::optional<BoxTuple> display_window, py::object metadata) {
    Frame frame;
    if (display_window) {
        const Box display = to_box(*display_window);
        frame.image = FloatImage(display, display, {});
    }
    for (auto [key, value] : arrays) set_channel(frame, key.cast<std::string>(), py::reinterpret_borrow<py::object>(value));
    if (!metadata.is_none())
        for (auto [key, value] : metadata.cast<py::dict>())
            frame.image.metadata[key.cast<std::string>()] = value.cast<std::string>();
    return frame;
}

ChannelSuffixes suffixes_from(const std::string& text) {
    if (const auto suffixes = parse_channel_suffixes(text)) return *suffixes;
    throw py::value_error("channel suffixes '" + text + "' are not one of: RGBA, rgba, redgreen");
}

ManifestHex manifest_hex_from(const std::string& text) {
    if (text == "float_bits") return ManifestHex::FloatBits;
    if (text == "raw_hash") return ManifestHex::RawHash;
    throw py::value_error("manifest_hex '" + text + "' is not one of: float_bits, raw_hash");
}

// A Frame whose ranks are its own, as Python's copies are: the rank arrays are views a script
// may write to. (Manifests cannot be changed from Python; they stay shared.)
Frame deep_copy(const Frame& frame) {
    Frame copy = frame;
    for (LoadedType& type : copy.cryptomattes) type.ranks = std::make_shared<const RankImage>(*type.ranks);
    return copy;
}

}  // namespace

void bind_frame(py::module_& m) {
    py::class_<MetadataView>(m, "Metadata",
                             "The string attributes of a Frame's image: a live, dict-like view "
                             "(a collections.abc.MutableMapping of str to str).")
        .def("__getitem__", [](const MetadataView& v, const std::string& key) {
            const auto it = v.map->find(key);
            if (it == v.map->end()) throw py::key_error(key);
            return it->second;
        })
        .def("__setitem__", [](MetadataView& v, const std::string& key, const std::string& value) { (*v.map)[key] = value; })
        .def("__delitem__", [](MetadataView& v, const std::string& key) {
            if (v.map->erase(key) == 0) throw py::key_error(key);
        })
        .def("__contains__", [](const MetadataView& v, const std::string& key) { return v.map->count(key) != 0; })
        .def("__len__", [](const MetadataView& v) { return v.map->size(); })
        .def("__iter__", [](const MetadataView& v) { return py::iter(py::cast(v.keys())); })
        .def("keys", &MetadataView::keys)
        .def("values", [](const MetadataView& v) {
            std::vector<std::string> out;
            for (const auto& [key, value] : *v.map) out.push_back(value);
            return out;
        })
        .def("items", [](const MetadataView& v) {
            std::vector<std::pair<std::string, std::string>> out(v.map->begin(), v.map->end());
            return out;
        })
        .def("get", [](const MetadataView& v, const std::string& key, py::object fallback) -> py::object {
            const auto it = v.map->find(key);
            if (it == v.map->end()) return fallback;
            return py::str(it->second);
        }, py::arg("key"), py::arg("default") = py::none())
        .def("to_dict", [](const MetadataView& v) { return *v.map; }, "A copy, as a dict.")
        .def("__eq__", [](const MetadataView& v, const std::map<std::string, std::string>& other) { return *v.map == other; }, py::is_operator())
        .def("__repr__", [](const MetadataView& v) { return py::repr(py::cast(*v.map)).cast<std::string>(); });
    py::module_::import("collections.abc").attr("MutableMapping").attr("register")(m.attr("Metadata"));

    py::class_<LoadedType>(m, "LoadedType",
                           "A Cryptomatte type held in a Frame: its name, ranks and manifest. A node's output "
                           "shares them with its input: read its rank arrays, do not write to them.")
        .def_property_readonly("name", [](const LoadedType& t) { return t.name; })
        .def_property_readonly(
            "ranks", [](const LoadedType& t) { return t.ranks.get(); }, py::return_value_policy::reference_internal)
        .def_property_readonly(
            "manifest", [](const LoadedType& t) { return t.manifest.get(); }, py::return_value_policy::reference_internal)
        .def_property_readonly("rank_count", [](const LoadedType& t) { return t.ranks->rank_count(); })
        .def("__repr__", [](const LoadedType& t) {
            return "<cryptomatte.LoadedType '" + t.name + "': " + std::to_string(t.ranks->rank_count()) + " ranks, " +
                   std::to_string(t.manifest->size()) + " names>";
        });
    m.attr("Layer") = m.attr("LoadedType");  // the older name

    py::class_<Frame>(m, "Frame",
                      "An image with named float channels and metadata, plus the Cryptomatte "
                      "types that travel with it: what node inputs and outputs are. Channel "
                      "arrays are float32 (h, w) over the display window, top row first.")
        .def(py::init<>(), "An empty frame (e.g. the image input of an Encryptomatte that starts a new type).")
        .def_static("from_arrays", &frame_from_arrays, py::arg("arrays"), py::arg("display_window") = py::none(),
                    py::arg("metadata") = py::none(),
                    "A frame from {channel: 2-D array}, all the same shape (h, w), e.g. the matte "
                    "input of an Encryptomatte: Frame.from_arrays({'A': matte}). The display window "
                    "is (0, 0, w-1, h-1) unless given.")
        .def_property_readonly("channels", [](const Frame& f) { return f.image.channels; },
                               "The image channels (not the ranks), in order.")
        .def("channel", &channel_array, py::arg("name"),
             "A copy of one channel, float32 (h, w) over the display window (0 outside the data window).")
        .def("set_channel", &set_channel, py::arg("name"), py::arg("array"),
             "Sets or adds a channel from a 2-D array shaped like the display window (or like the "
             "image's window). Other dtypes are converted to float32.")
        .def("__contains__", [](const Frame& f, const std::string& name) { return f.image.find_channel(name).has_value(); })
        .def_property(
            "metadata", py::cpp_function([](Frame& f) { return MetadataView{&f.image.metadata}; }, py::keep_alive<0, 1>()),
            [](Frame& f, py::dict values) {
                f.image.metadata.clear();
                for (auto [key, value] : values) f.image.metadata[key.cast<std::string>()] = value.cast<std::string>();
            },
            "The image's string attributes (not the cryptomatte/ ones), a live dict-like view.")
        .def_property_readonly("cryptomattes",
                               [](const Frame& f) {
                                   std::vector<std::string> names;
                                   for (const LoadedType& t : f.cryptomattes) names.push_back(t.name);
                                   return names;
                               },
                               "The names of the Cryptomatte types in the frame.")
        .def_property_readonly("unloaded",
                               [](const Frame& f) {
                                   std::map<std::string, std::string> out;
                                   for (const UnloadedType& u : f.unloaded) out[u.name] = u.reason;
                                   return out;
                               },
                               "The file's types that load_frame could not decode: {name: reason}. "
                               "Their channels stay in the image.")
        .def_property_readonly("warnings",
                               [](const Frame& f) {
                                   std::vector<std::string> out;
                                   for (const Warning& w : f.warnings) out.push_back(w.text());
                                   return out;
                               },
                               "What load_frame noticed, as 'FILE: TYPE: message' texts: the file's and "
                               "each loaded type's warnings, and 'not loaded: <reason>' per unloaded type.")
        .def("cryptomatte", &Frame::cryptomatte, py::arg("name") = "", py::return_value_policy::reference_internal,
             "The LoadedType named `name`, or the only one when `name` is ''. Raises cryptomatte.Error otherwise.")
        .def_property_readonly("display_window", [](const Frame& f) { return to_tuple(f.display_window()); })
        .def_property_readonly("window", [](const Frame& f) { return to_tuple(f.image.window); },
                               "The pixels the image channels hold (the data window).")
        .def("copy", &deep_copy, "A deep copy.")
        .def("__copy__", &deep_copy)
        .def("__deepcopy__", [](const Frame& f, py::dict) { return deep_copy(f); }, py::arg("memo"))
        .def("__repr__", [](const Frame& f) {
            const Box d = f.display_window();
            return "<cryptomatte.Frame " + std::to_string(d.empty() ? 0 : d.width()) + "x" +
                   std::to_string(d.empty() ? 0 : d.height()) + ": " + std::to_string(f.image.channels.size()) +
                   " channels, " + std::to_string(f.cryptomattes.size()) + " cryptomattes>";
        });

    m.def(
        "load_frame",
        [](const CryptomatteFile& file, bool image_channels, std::vector<std::string> types, int threads) {
            FrameLoadOptions options;
            options.image_channels = image_channels;
            options.types = std::move(types);
            py::gil_scoped_release release;
            return load_frame(file, options, threads);
        },
        py::arg("file"), py::arg("image_channels") = true, py::arg("types") = std::vector<std::string>{},
        py::arg("threads") = 0,
        "Decodes a File into a Frame: the ranks of `types` (default: every usable type) and, with "
        "image_channels, the other channels (beauty, AOVs) and string attributes.");

    m.def(
        "read_image",
        [](const std::filesystem::path& path) {
            Frame frame;
            py::gil_scoped_release release;
            frame.image = read_image(path);
            frame.source = path;  // so write_frame never overwrites it
            return frame;
        },
        py::arg("path"),
        "Reads every channel of a plain image as float (EXR: the first part; other formats "
        "through OpenImageIO) into a Frame without Cryptomatte types.");

    m.def(
        "write_frame",
        [](const std::filesystem::path& path, const Frame& frame, const std::string& compression, bool sidecar_manifests,
           bool multi_part, const std::string& suffixes, const std::string& manifest_hex,
           std::vector<std::filesystem::path> inputs, bool half_ranks, int threads) {
            CryptomatteWriteOptions options;
            options.half_ranks = half_ranks;
            options.compression = compression;
            options.sidecar_manifests = sidecar_manifests;
            options.multi_part = multi_part;
            options.suffixes = suffixes_from(suffixes);
            options.manifest_hex = manifest_hex_from(manifest_hex);
            options.inputs = std::move(inputs);
            Frame copy = frame;
            py::gil_scoped_release release;
            write_frame(path, std::move(copy), options, threads);
        },
        py::arg("path"), py::arg("frame"), py::arg("compression") = "zip", py::arg("sidecar_manifests") = false,
        py::arg("multi_part") = false, py::arg("suffixes") = "RGBA", py::arg("manifest_hex") = "float_bits",
        py::arg("inputs") = std::vector<std::filesystem::path>{}, py::arg("half_ranks") = false,
        py::arg("threads") = 0,
        "Writes a Frame. With Cryptomatte types: a Cryptomatte EXR (keys and manifests "
        "regenerated; suffixes 'RGBA', 'rgba' or 'redgreen'; manifest_hex 'float_bits' or "
        "'raw_hash'); without, a plain image by extension (.exr, .png, .tif; any other is refused). Written "
        "through a temporary file; `inputs` are paths that must not be overwritten; half_ranks stores ranks as half floats (only to test that "
        "readers refuse them); an EXR compresses on `threads` threads (0: every core).");
}

}  // namespace cryptomatte::python
