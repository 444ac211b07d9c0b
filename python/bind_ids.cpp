// IDs: MurmurHash3_x86_32, the exponent fix, hex and <float> forms (cryptomatte/id.h).
#include "bindings.h"

namespace cryptomatte::python {

void bind_ids(py::module_& m) {
    m.def(
        "murmur3_32",
        [](const std::string& data, std::uint32_t seed) { return murmur3_32(data, seed); },
        py::arg("data"), py::arg("seed") = 0,
        "MurmurHash3_x86_32 of `data` (bytes, or a str as UTF-8): the raw 32-bit hash, before "
        "the exponent fix. murmur3_32('torus') == 0xf19c73fd.");
    m.def(
        "apply_exponent_fix", [](std::uint32_t hash) { return apply_exponent_fix(hash); },
        py::arg("hash"),
        "The spec's exponent fix: the 32 bits a raw hash becomes so that its float is never a "
        "denormal, an infinity or a NaN. Idempotent.");
    m.def(
        "hash_name", [](const std::string& name) { return id_to_float(id_from_name(name)); },
        py::arg("name"),
        "The float ID the pixels store for `name`: hash_name('torus') == -1.54943624832e+30.");
    m.def(
        "name_to_hex", [](const std::string& name) { return id_to_hex(id_from_name(name)); },
        py::arg("name"), "The ID of `name` as a manifest stores it: 8 lowercase hex digits.");
    m.def(
        "hex_to_float",
        [](const std::string& hex) {
            const auto bits = parse_hex32(hex);
            if (!bits) throw py::value_error("not 8 hex digits: '" + hex + "'");
            return id_to_float(*bits);
        },
        py::arg("hex"), "The float whose bits are these 8 hex digits (a manifest value).");
    m.def(
        "float_to_hex", [](float value) { return id_to_hex(id_from_float(value)); }, py::arg("value"),
        "The 8 hex digits of a float ID's bits (the value rounded to float32 first).");
    m.def(
        "float_to_id", [](float value) { return id_from_float(value); }, py::arg("value"),
        "The 32 bits of a float ID, as an int.");
    m.def(
        "id_to_float", [](Id id) { return id_to_float(id); }, py::arg("id"),
        "The float whose bits are the int `id`.");
    m.def(
        "format_float_id", [](py::object id) { return format_float_id(id_from_py(id)); },
        py::arg("id"),
        "An ID as the Nuke gizmo writes one that has no name: '<%.12g>'. Takes hex, a float or "
        "the bits.");
    m.def(
        "parse_float_id",
        [](const std::string& text) -> std::optional<float> {
            const auto id = parse_float_id(text);
            if (!id) return std::nullopt;
            return id_to_float(*id);
        },
        py::arg("text"), "A decimal ID as typed, '<1.2e-5>' or '1.2e-5', as float32; None if invalid.");
}

}  // namespace cryptomatte::python
