// What a selection is made of: the manifest (names and IDs), the matte list grammar and
// wildcards (cryptomatte/manifest.h, cryptomatte/matte_list.h).
#include "bindings.h"

#include <cryptomatte/manifest.h>

#include <algorithm>
#include <vector>

namespace cryptomatte::python {

namespace {

PyObject* g_entry_type = nullptr;  // cryptomatte.MatteEntry, a named tuple

const char* kind_name(MatteEntry::Kind kind) {
    switch (kind) {
        case MatteEntry::Kind::Name: return "name";
        case MatteEntry::Kind::Pattern: return "pattern";
        case MatteEntry::Kind::Id: return "id";
    }
    return "name";
}

py::list entries_to_py(const MatteList& list) {
    py::list out;
    for (const MatteEntry& e : list.entries()) out.append(entry_to_py(e));
    return out;
}

MatteList list_from_entries(py::handle entries) {
    std::vector<MatteEntry> out;
    for (py::handle e : py::iter(entries)) out.push_back(entry_from_py(e));
    return MatteList(std::move(out));
}

py::list names_of(const std::vector<std::string_view>& names) {
    py::list out;
    for (std::string_view n : names) out.append(py::str(n.data(), n.size()));
    return out;
}

// IDs as a set of hex strings, or as a list of floats in increasing order.
py::object ids_to_py(const IdSet& ids, bool floats) {
    if (floats) {
        std::vector<float> values;
        values.reserve(ids.size());
        for (Id id : ids) values.push_back(id_to_float(id));
        std::sort(values.begin(), values.end());
        return py::cast(values);
    }
    py::set out;
    for (Id id : ids) out.add(id_to_hex(id));
    return out;
}

const char* kResolveDoc =
    "The IDs the list selects: inclusions, then exclusions removed; a list of only exclusions "
    "starts from every manifest name. Names missing from the manifest (or with manifest=None) "
    "are hashed; patterns match manifest names only. Both are reported as "
    "CryptomatteWarning. Returns a set of 8-digit hex strings, or with floats=True a sorted "
    "list of float IDs.";

}  // namespace

py::object entry_to_py(const MatteEntry& entry) {
    return py::reinterpret_borrow<py::object>(g_entry_type)(kind_name(entry.kind), entry.text,
                                                            entry.exclude);
}

MatteEntry entry_from_py(py::handle value) {
    if (py::isinstance<py::str>(value)) {
        const MatteList parsed = MatteList::parse(value.cast<std::string>());
        if (parsed.entries().size() != 1)
            throw py::value_error("expected one matte-list entry, got " +
                                  std::to_string(parsed.entries().size()) + ": " +
                                  py::repr(value).cast<std::string>());
        return parsed.entries().front();
    }
    if (!py::isinstance<py::sequence>(value))
        throw py::type_error("a matte-list entry is (kind, text[, exclude]) or its text, got " +
                             py::repr(value).cast<std::string>());
    const auto items = py::reinterpret_borrow<py::sequence>(value);
    if (items.size() != 2 && items.size() != 3)
        throw py::value_error("a matte-list entry is (kind, text[, exclude]), got " +
                              py::repr(value).cast<std::string>());
    const auto kind = items[0].cast<std::string>();
    auto text = items[1].cast<std::string>();
    const bool exclude = items.size() == 3 && items[2].cast<bool>();
    if (kind == "name") return MatteEntry::name(std::move(text), exclude);
    if (kind == "pattern") return MatteEntry::pattern(std::move(text), exclude);
    if (kind == "id") {
        const auto id = parse_float_id(text);
        if (!id) throw py::value_error("not a <float> ID: '" + text + "'");
        MatteEntry entry = MatteEntry::raw_id(*id, exclude);
        entry.text = std::move(text);  // as written, so formatting gives it back
        return entry;
    }
    throw py::value_error("matte-list entry kind '" + kind + "' is not one of: name, pattern, id");
}

MatteList matte_list_from_py(py::handle value, const Location& where) {
    if (py::isinstance<py::str>(value)) return MatteList::parse(value.cast<std::string>(), where);
    if (py::isinstance<MatteList>(value)) return value.cast<MatteList>();
    // Say what was expected rather than "'int' object is not iterable".
    if (!py::isinstance<py::iterable>(value))
        throw py::type_error("matte_list: expected matte-list text, a MatteList or entries (kind, text[, exclude]), "
                             "got " + py::str(py::type::of(value).attr("__name__")).cast<std::string>());
    return list_from_entries(value);
}

void bind_selection(py::module_& m) {
    {
        py::object entry = py::module_::import("collections")
                               .attr("namedtuple")("MatteEntry", py::make_tuple("kind", "text", "exclude"));
        entry.attr("__module__") = "cryptomatte";
        entry.attr("__doc__") =
            "One matte-list entry: kind is 'name' (a literal name), 'pattern' (holds an "
            "unescaped *, ? or [set]) or 'id' (text is the float between < and >, as written); "
            "exclude is True for an entry written with a leading '-'.";
        g_entry_type = entry.inc_ref().ptr();
        m.attr("MatteEntry") = entry;
    }

    py::class_<Manifest>(m, "Manifest",
                         "The manifest of one Cryptomatte type: names and their IDs, indexed "
                         "both ways. IDs are 8-digit lowercase hex strings, as manifests store "
                         "them; lookups also take a float ID or its 32 bits.")
        .def(py::init<>(), "An empty manifest.")
        .def_static(
            "parse",
            [](const std::string& json, const std::string& file, const std::string& type) {
                Warnings warnings;
                Manifest manifest = Manifest::parse(json, file, type, &warnings);
                issue_warnings(warnings);
                return manifest;
            },
            py::arg("json"), py::arg("file") = "", py::arg("type") = "",
            "Parses a manifest JSON object {\"name\": \"8 hex digits\", ...}, repairing the "
            "known field breakages (each reported as a CryptomatteWarning). Raises "
            "cryptomatte.Error naming `file` and `type` (the type's name) otherwise.")
        .def("__len__", &Manifest::size)
        .def(
            "__contains__", [](const Manifest& mf, const std::string& name) { return mf.find(name).has_value(); },
            py::arg("name"))
        .def(
            "__getitem__",
            [](const Manifest& mf, const std::string& name) {
                const auto id = mf.find(name);
                if (!id) throw py::key_error(name);
                return id_to_hex(*id);
            },
            py::arg("name"), "The hex ID of `name`; KeyError when it is not in the manifest.")
        .def(
            "__iter__",
            [](const Manifest& mf) {
                py::list names;
                for (const ManifestEntry& e : mf.entries()) names.append(e.name);
                return py::iter(names);
            },
            "The names, in manifest order.")
        .def(
            "names",
            [](const Manifest& mf) {
                std::vector<std::string> names;
                names.reserve(mf.size());
                for (const ManifestEntry& e : mf.entries()) names.push_back(e.name);
                return names;
            },
            "Every name, in manifest order.")
        .def(
            "items",
            [](const Manifest& mf) {
                py::list items;
                for (const ManifestEntry& e : mf.entries()) items.append(py::make_tuple(e.name, id_to_hex(e.id)));
                return items;
            },
            "(name, hex) pairs, in manifest order.")
        .def(
            "find",
            [](const Manifest& mf, const std::string& name) -> std::optional<std::string> {
                const auto id = mf.find(name);
                if (!id) return std::nullopt;
                return id_to_hex(*id);
            },
            py::arg("name"), "The hex ID of `name`, or None.")
        .def(
            "names_for", [](const Manifest& mf, py::object id) { return names_of(mf.names_for(id_from_py(id))); },
            py::arg("id"),
            "Every name with this ID (hex string, float or bits), in manifest order; several on "
            "a collision, none when unknown.")
        .def(
            "contains_id", [](const Manifest& mf, py::object id) { return mf.contains(id_from_py(id)); },
            py::arg("id"), "Whether some name has this ID.")
        .def(
            "collisions",
            [](const Manifest& mf) {
                py::list out;
                for (const Collision& c : mf.collisions()) out.append(py::make_tuple(id_to_hex(c.id), c.names));
                return out;
            },
            "Names that share one ID, whose mattes cannot be told apart: a list of "
            "(hex, [names]).")
        .def_property_readonly("exponent_fixed_count", &Manifest::exponent_fixed_count,
                               "How many hex values needed the exponent fix (non-zero: the writer "
                               "stored raw hashes, as Blender does).")
        .def("to_json", &Manifest::to_json, "The manifest as a compact JSON object.")
        .def("__repr__", [](const Manifest& mf) {
            return "<cryptomatte.Manifest: " + std::to_string(mf.size()) + " names>";
        });

    py::class_<MatteList>(m, "MatteList",
                          "A matte list, the selection text typed into the Nuke gizmo, e.g. "
                          "'bunny, \"name, with comma\", sphere_*, -sphere_2, <1.2e-5>'. The "
                          "grammar is in docs/matte-list.md.")
        .def(py::init([](py::object value) {
                 if (value.is_none()) return MatteList();
                 return matte_list_from_py(value);
             }),
             py::arg("value") = py::none(),
             "From matte-list text (parsed), from entries (kind, text[, exclude]), or empty.")
        .def_static(
            "parse", [](const std::string& text) { return MatteList::parse(text); }, py::arg("text"),
            "Parses matte-list text. Raises cryptomatte.Error(\"matte list: <reason> at column "
            "N\") on unbalanced quotes, a dangling escape, an empty entry or a bad <float>.")
        .def("format", &MatteList::format,
             "The list as the gizmo's knob holds it: comma-and-space separated, quoted where needed.")
        .def("__str__", &MatteList::format)
        .def("__repr__",
             [](const MatteList& l) { return "MatteList(" + py::repr(py::str(l.format())).cast<std::string>() + ")"; })
        .def_property_readonly("entries", &entries_to_py,
                               "The entries, as MatteEntry(kind, text, exclude) named tuples.")
        .def("__len__", [](const MatteList& l) { return l.entries().size(); })
        .def("__iter__", [](const MatteList& l) { return py::iter(entries_to_py(l)); })
        .def("__eq__", [](const MatteList& a, const MatteList& b) { return a.entries() == b.entries(); })
        .def(
            "resolve",
            [](const MatteList& l, const Manifest* manifest, bool floats) {
                Warnings warnings;
                const IdSet ids = l.resolve(manifest, &warnings);
                issue_warnings(warnings);
                return ids_to_py(ids, floats);
            },
            py::arg("manifest") = py::none(), py::arg("floats") = false, kResolveDoc)
        .def("expanded", &MatteList::expanded, py::arg("manifest"),
             "Each pattern replaced by the manifest names it matches, in manifest order; names "
             "and IDs kept (the gizmo's 'expand wildcards').")
        .def(
            "add", [](MatteList& l, py::object entry) { l.add(entry_from_py(entry)); }, py::arg("entry"),
            "Adds an entry: (kind, text[, exclude]), or text holding one entry ('bunny', "
            "'<1.5>', '-sphere*').")
        .def(
            "remove", [](MatteList& l, py::object entry) { return l.remove(entry_from_py(entry)); },
            py::arg("entry"), "Removes an entry; False when it was not there. IDs compare by bits.");

    m.def(
        "parse_matte_list", [](const std::string& text) { return entries_to_py(MatteList::parse(text)); },
        py::arg("text"), "The entries of matte-list text, as MatteEntry(kind, text, exclude) tuples.");
    m.def(
        "format_matte_list", [](py::object entries) { return list_from_entries(entries).format(); },
        py::arg("entries"),
        "Matte-list text for entries (kind, text[, exclude]): format_matte_list("
        "parse_matte_list(s)) gives s back for text the gizmo wrote.");
    m.def("wildcard_match", &wildcard_match, py::arg("glob"), py::arg("name"),
          "fnmatch-style and case-sensitive: '*' any run, '?' one UTF-8 character, '[set]' with "
          "ranges and '!'/'^' negation, '\\x' the literal x.");
    m.def("escape_wildcards", &escape_wildcards, py::arg("literal"),
          "The glob that matches exactly `literal` (escapes * ? [ ] \\).");
}

}  // namespace cryptomatte::python
