// The host-neutral nodes: parameters, and Keyer, Decryptomatte, Encryptomatte and Preview
// run on Frames (cryptomatte/node.h, nodes/*.h).
#include "bindings.h"

#include <cryptomatte/node.h>
#include <cryptomatte/nodes/decryptomatte.h>
#include <cryptomatte/nodes/encryptomatte.h>
#include <cryptomatte/nodes/keyer.h>
#include <cryptomatte/nodes/preview_node.h>
#include <cryptomatte/pick.h>

#include <climits>
#include <vector>

namespace cryptomatte::python {

namespace {

// A Python value as a parameter value; core validates it against the parameter's spec.
ParamValue param_value(const std::string& name, py::handle value) {
    if (py::isinstance<py::bool_>(value)) return value.cast<bool>();
    if (PyIndex_Check(value.ptr())) {
        int overflow = 0;
        const long long v = PyLong_AsLongLongAndOverflow(py::reinterpret_steal<py::object>(PyNumber_Index(value.ptr())).ptr(), &overflow);
        if (overflow != 0 || v < INT_MIN || v > INT_MAX)
            throw Error("parameter '" + name + "': " + py::repr(value).cast<std::string>() + " does not fit an int");
        return static_cast<int>(v);
    }
    if (PyFloat_Check(value.ptr()) || py::hasattr(value, "__float__")) return value.cast<double>();
    if (py::isinstance<py::str>(value)) return value.cast<std::string>();
    throw py::type_error("parameter '" + name + "': expected bool, int, float or str, got " +
                         py::repr(py::type::handle_of(value)).cast<std::string>());
}

void set_param(Parameters& p, const std::string& name, py::object value) { p.set(name, param_value(name, value)); }

void set_params(Parameters& p, const py::dict& values) {
    for (auto [key, value] : values) set_param(p, key.cast<std::string>(), py::reinterpret_borrow<py::object>(value));
}

py::dict spec_dict(const ParamSpec& s) {
    py::dict d;
    d["name"] = s.name;
    d["kind"] = to_string(s.kind);
    d["default"] = s.default_value;
    d["help"] = s.help;
    if (s.kind == ParamKind::Choice) d["choices"] = s.choices;
    if (s.kind == ParamKind::Int || s.kind == ParamKind::Float) {
        d["min"] = s.min;
        d["max"] = s.max;
    }
    return d;
}

py::dict params_dict(const Parameters& p) {
    py::dict d;
    for (const ParamSpec& s : p.specs()) d[py::str(s.name)] = p.get(s.name);
    return d;
}

bool has_param(const Parameters& p, const std::string& name) {
    for (const ParamSpec& s : p.specs())
        if (s.name == name) return true;
    return false;
}

// A node class whose constructor takes parameters as keyword arguments.
template <typename T>
std::unique_ptr<T> make_node(const py::kwargs& params) {
    auto node = std::make_unique<T>();
    set_params(node->parameters(), params);
    return node;
}

Frame evaluate(const Node& node, py::object inputs, const std::optional<BoxTuple>& region, int threads) {
    std::vector<py::object> held;  // keeps the frames alive while core reads them
    if (py::isinstance<Frame>(inputs)) held.push_back(py::reinterpret_borrow<py::object>(inputs));
    else
        for (py::handle item : py::iter(inputs)) held.push_back(py::reinterpret_borrow<py::object>(item));
    std::vector<const Frame*> frames;
    for (const py::object& f : held) {
        if (!py::isinstance<Frame>(f))
            throw py::type_error(std::string(node.type_name()) + ".evaluate: inputs must be Frame objects, got " +
                                 py::repr(py::type::handle_of(f)).cast<std::string>());
        frames.push_back(&f.cast<const Frame&>());
    }
    const std::optional<Box> box = to_box(region);
    py::gil_scoped_release release;
    return node.evaluate(std::span<const Frame* const>(frames), box, threads);
}

py::object keyer_pick(Keyer& keyer, const Frame& frame, int x, int y, bool remove, bool nuke) {
    if (nuke) y = nuke_to_display_y(frame.display_window(), y);
    const auto entry = keyer.pick(frame, x, y, remove ? Keyer::PickAction::Remove : Keyer::PickAction::Add);
    if (!entry) return py::none();
    return entry_to_py(*entry);
}

const char* kPickDoc =
    "The Nuke picker at (x, y), display coordinates (nuke=True: y from the bottom): takes the "
    "first rank with a non-zero ID and coverage that is not yet selected (add) or is selected "
    "(remove), so repeated clicks reach deeper ranks, and updates the matte_list parameter. "
    "Returns the MatteEntry added or removed, or None.";

}  // namespace

void bind_nodes(py::module_& m) {
    py::class_<Parameters>(m, "Parameters",
                           "The named, typed parameters of a node, dict-like: p['clamp'] = True. "
                           "Setting validates the value (type, range, choices) and raises "
                           "cryptomatte.Error(\"parameter 'name': reason\") when it is wrong.")
        .def("__getitem__", [](const Parameters& p, const std::string& name) { return p.get(name); }, py::arg("name"))
        .def("__setitem__", &set_param, py::arg("name"), py::arg("value"))
        .def("__contains__", &has_param, py::arg("name"))
        .def("__len__", [](const Parameters& p) { return p.specs().size(); })
        .def("__iter__", [](const Parameters& p) { return py::iter(params_dict(p)); })
        .def("keys", [](const Parameters& p) { return params_dict(p).attr("keys")(); })
        .def("values", [](const Parameters& p) { return params_dict(p).attr("values")(); })
        .def("items", [](const Parameters& p) { return params_dict(p).attr("items")(); })
        .def("to_dict", &params_dict, "Every parameter and its value.")
        .def("get", [](const Parameters& p, const std::string& name) { return p.get(name); }, py::arg("name"),
             "The value of a parameter; cryptomatte.Error for an unknown name.")
        .def("set", &set_param, py::arg("name"), py::arg("value"), "Sets a parameter, validated.")
        .def("update", [](Parameters& p, const py::kwargs& values) { set_params(p, values); },
             "Sets several parameters from keyword arguments.")
        .def("set_from_text", &Parameters::set_from_text, py::arg("name"), py::arg("text"),
             "Parses text by the parameter's kind ('true'/'false'/'1'/'0', numbers, strings), as CLI flags do.")
        .def("reset", &Parameters::reset, "Every parameter back to its default.")
        .def(
            "specs",
            [](const Parameters& p) {
                py::list out;
                for (const ParamSpec& s : p.specs()) out.append(spec_dict(s));
                return out;
            },
            "Each parameter's spec: {name, kind, default, help[, choices][, min, max]}.")
        .def(
            "spec", [](const Parameters& p, const std::string& name) { return spec_dict(p.spec(name)); },
            py::arg("name"))
        .def("to_json", &Parameters::to_json, "A JSON object of every parameter.")
        .def("from_json", &Parameters::from_json, py::arg("json"), py::arg("source") = "",
             "Sets the parameters a JSON object names; errors name `source` (e.g. the params file).")
        .def("__repr__", [](const Parameters& p) { return "Parameters(" + py::repr(params_dict(p)).cast<std::string>() + ")"; });

    py::class_<Node>(m, "Node",
                     "A host-neutral compositing node: parameters, Frames in, a Frame out, over a "
                     "region and a thread count. Create with cryptomatte.create_node(type_name) "
                     "or a node class: Keyer, Decryptomatte, Encryptomatte, Preview.")
        .def_property_readonly("type_name", [](const Node& n) { return std::string(n.type_name()); })
        .def_property_readonly("input_names", &Node::input_names,
                               "What each input Frame is: ['image'], or ['image', 'matte'] for Encryptomatte.")
        .def_property_readonly(
            "parameters", [](Node& n) { return &n.parameters(); }, py::return_value_policy::reference_internal)
        .def(
            "set", [](Node& n, const std::string& name, py::object value) { set_param(n.parameters(), name, value); },
            py::arg("name"), py::arg("value"), "Sets a parameter, validated (cryptomatte.Error when wrong).")
        .def("get", [](const Node& n, const std::string& name) { return n.parameters().get(name); }, py::arg("name"))
        .def("params_json", [](const Node& n) { return n.parameters().to_json(); },
             "The parameters as a JSON object, the format of the CLI's --params files.")
        .def(
            "load_params_json",
            [](Node& n, const std::string& json, const std::string& source) { n.parameters().from_json(json, source); },
            py::arg("json"), py::arg("source") = "", "Sets the parameters a JSON object names.")
        .def("evaluate", &evaluate, py::arg("inputs"), py::arg("region") = py::none(), py::arg("threads") = 0,
             "Runs the node on a Frame (or a list of Frames, one per input_names entry) and "
             "returns the output Frame. `region` is (xmin, ymin, xmax, ymax) in display "
             "coordinates, default the first input's display window; threads=0 uses every core.")
        .def("__repr__", [](const Node& n) {
            return "<cryptomatte." + std::string(n.type_name()) + " " + n.parameters().to_json() + ">";
        });

    py::class_<Keyer, Node>(m, "Keyer",
                            "The Cryptomatte keyer, at parity with the Nuke gizmo. Parameters: layer (the type), "
                            "matte_list, output_channel ('A'), preview ('colors' | 'edges' | 'none'), "
                            "matte_only, single_selection, remove_channels, unpremultiply, clamp.")
        .def(py::init(&make_node<Keyer>), "A Keyer; keyword arguments set parameters.")
        .def(
            "pick",
            [](Keyer& k, const Frame& frame, int x, int y, bool add, bool nuke) {
                return keyer_pick(k, frame, x, y, !add, nuke);
            },
            py::arg("frame"), py::arg("x"), py::arg("y"), py::arg("add") = true, py::arg("nuke") = false, kPickDoc)
        .def(
            "selection",
            [](const Keyer& k, const Frame& frame) {
                Warnings warnings;
                const IdSet ids = k.selection(frame, &warnings);
                issue_warnings(warnings);
                py::set out;
                for (Id id : ids) out.add(id_to_hex(id));
                return out;
            },
            py::arg("frame"), "The matte list resolved against the chosen type of `frame`: a set of hex IDs.");

    py::class_<Decryptomatte, Node>(m, "Decryptomatte",
                                    "One matte channel per selected name, or per every name (all=True), "
                                    "in one pass. Parameters: layer (the type), matte_list, all, clamp. Channel names "
                                    "are sanitised; the real names are in the metadata as "
                                    "decryptomatte/channel/<channel>.")
        .def(py::init(&make_node<Decryptomatte>), "A Decryptomatte; keyword arguments set parameters.")
        .def(
            "plan",
            [](const Decryptomatte& d, const Manifest& manifest) {
                Warnings warnings;
                const auto channels = d.plan(manifest, &warnings);
                issue_warnings(warnings);
                py::list out;
                for (const DecryptChannel& c : channels) {
                    std::vector<std::string> ids;
                    for (Id id : c.ids) ids.push_back(id_to_hex(id));
                    out.append(py::make_tuple(c.channel, c.name, ids));
                }
                return out;
            },
            py::arg("manifest"), "The channels the node would make: a list of (channel, name, [hex IDs]).");

    py::class_<Encryptomatte, Node>(m, "Encryptomatte",
                                    "Builds a Cryptomatte type from a matte and a name, or adds a named "
                                    "matte to an existing type. Inputs: [image, matte]. Parameters: layer (the "
                                    "type, 'CryptoObject'), name (required), matte_channel ('A'), merge ('over' "
                                    "| 'under'), ranks (6).")
        .def(py::init(&make_node<Encryptomatte>), "An Encryptomatte; keyword arguments set parameters.");

    py::class_<PreviewNode, Node>(m, "Preview",
                                  "The keyable colour image (R, G, B) alone. Parameters: layer (the type), mode "
                                  "('colors' | 'edges'), matte_list (highlighted).")
        .def(py::init(&make_node<PreviewNode>), "A Preview node; keyword arguments set parameters.");

    m.def("node_types", &node_types, "The node type names: Keyer, Decryptomatte, Encryptomatte, Preview.");
    m.def(
        "create_node",
        [](const std::string& type_name, const py::kwargs& params) {
            std::unique_ptr<Node> node = create_node(type_name);
            set_params(node->parameters(), params);
            return node;
        },
        py::arg("type_name"),
        "A node by type name ('Keyer', 'Decryptomatte', 'Encryptomatte', 'Preview'); keyword "
        "arguments set parameters. Raises cryptomatte.Error for an unknown type.");
    m.def(
        "keyer_pick",
        [](Node& node, const Frame& frame, int x, int y, bool remove, bool nuke) {
            auto* keyer = dynamic_cast<Keyer*>(&node);
            if (!keyer) throw py::type_error("keyer_pick needs a Keyer, got " + std::string(node.type_name()));
            return keyer_pick(*keyer, frame, x, y, remove, nuke);
        },
        py::arg("node"), py::arg("frame"), py::arg("x"), py::arg("y"), py::arg("remove") = false,
        py::arg("nuke") = false, kPickDoc);
}

}  // namespace cryptomatte::python
