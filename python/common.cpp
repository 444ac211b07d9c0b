// The error convention, warnings, and the conversions shared by every concept.
#include "bindings.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <utility>

namespace cryptomatte::python {

namespace {

// Module-lifetime references, created once in bind_errors().
PyObject* g_error = nullptr;
PyObject* g_warning = nullptr;

std::string repr_of(py::handle value) { return py::repr(value).cast<std::string>(); }

constexpr double kMegabyte = 1024.0 * 1024.0;

double initial_budget_mb() {
    if (const char* text = std::getenv("CRYPTOMATTE_DENSE_BUDGET_MB")) {
        char* end = nullptr;
        const double mb = std::strtod(text, &end);
        if (end != text && *end == '\0' && std::isfinite(mb) && mb >= 0) return mb;
    }
    return 4096.0;
}

double g_budget_mb = initial_budget_mb();

std::string size_text(double bytes) {
    if (bytes >= 1024.0 * kMegabyte) return fmt::format("{:.1f} GB", bytes / (1024.0 * kMegabyte));
    return fmt::format("{:.1f} MB", bytes / kMegabyte);
}

}  // namespace

void bind_errors(py::module_& m) {
    g_error = PyErr_NewExceptionWithDoc(
        "cryptomatte.Error",
        "A failure reported by the Cryptomatte library.\n\n"
        "str(e) is the library's message, \"FILE: TYPE: reason\" with empty parts left out: "
        "the text the CLI prints after 'cryptomatte: error: '. The parts are also available as "
        "e.file, e.type (the Cryptomatte type's name; e.layer is the same, the older name) and "
        "e.reason.",
        PyExc_RuntimeError, nullptr);
    if (!g_error) throw py::error_already_set();
    m.add_object("Error", py::handle(g_error));

    g_warning = PyErr_NewExceptionWithDoc(
        "cryptomatte.CryptomatteWarning",
        "Something recoverable a person should hear about: a matte-list name that had to be "
        "hashed because the manifest lacks it, a pattern that matched nothing, a repaired "
        "manifest. The text is \"FILE: TYPE: message\".",
        PyExc_UserWarning, nullptr);
    if (!g_warning) throw py::error_already_set();
    m.add_object("CryptomatteWarning", py::handle(g_warning));

    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const Error& e) {
            py::object error = py::reinterpret_borrow<py::object>(g_error)(e.what());
            error.attr("file") = e.file();
            error.attr("type") = e.type();
            error.attr("layer") = e.type();  // the older name of `type`, kept for existing scripts
            error.attr("reason") = e.reason();
            PyErr_SetObject(g_error, error.ptr());
        }
    });
}

void issue_warnings(const Warnings& warnings) {
    for (const Warning& w : warnings)
        if (PyErr_WarnEx(g_warning, w.text().c_str(), 1) < 0) throw py::error_already_set();
}

std::size_t dense_budget_bytes() { return static_cast<std::size_t>(g_budget_mb * kMegabyte); }

void set_dense_budget_mb(double megabytes) {
    if (!std::isfinite(megabytes) || megabytes < 0)
        throw py::value_error(fmt::format("dense budget: expected megabytes >= 0, got {}", megabytes));
    g_budget_mb = megabytes;
}

void check_dense_budget(const Location& where, const std::string& what, double bytes, const std::string& way_out) {
    if (bytes <= static_cast<double>(dense_budget_bytes())) return;
    throw Error(where.file, where.type,
                fmt::format("{} need {} as float32 arrays, over the dense budget of {} "
                            "(cryptomatte.set_dense_budget_mb); {}",
                            what, size_text(bytes), size_text(static_cast<double>(dense_budget_bytes())), way_out),
                "over-budget");
}

BoxTuple to_tuple(const Box& box) { return {box.xmin, box.ymin, box.xmax, box.ymax}; }

Box to_box(const BoxTuple& t) { return Box{std::get<0>(t), std::get<1>(t), std::get<2>(t), std::get<3>(t)}; }

std::optional<Box> to_box(const std::optional<BoxTuple>& t) {
    if (!t) return std::nullopt;
    return to_box(*t);
}

Id id_from_py(py::handle value) {
    if (py::isinstance<py::str>(value)) {
        const auto text = value.cast<std::string>();
        if (!text.empty() && text.front() == '<') {
            if (const auto id = parse_float_id(text)) return *id;
        } else if (const auto hex = parse_hex32(text)) {
            return *hex;
        }
        throw py::value_error("not an ID: " + repr_of(value) +
                              " (give 8 hex digits, a '<float>', a float or an int)");
    }
    if (py::isinstance<py::bool_>(value)) throw py::type_error("not an ID: " + repr_of(value));
    if (PyIndex_Check(value.ptr())) {
        const auto bits = value.cast<long long>();
        if (bits < 0 || bits > 0xffffffffLL)
            throw py::value_error("not an ID: " + repr_of(value) + " is not a 32-bit pattern");
        return static_cast<Id>(bits);
    }
    if (PyFloat_Check(value.ptr()) || py::hasattr(value, "__float__"))
        return id_from_float(static_cast<float>(value.cast<double>()));
    throw py::type_error("not an ID: " + repr_of(value) +
                         " (give 8 hex digits, a '<float>', a float or an int)");
}

IdSet id_set_from_py(py::handle iterable) {
    if (py::isinstance<py::str>(iterable))
        throw py::type_error("expected an iterable of IDs, not a str; wrap it in a list");
    IdSet ids;
    for (py::handle item : py::iter(iterable)) ids.insert(id_from_py(item));
    return ids;
}

py::array image_to_array(FloatImage&& image, bool squeeze) {
    auto* owned = new FloatImage(std::move(image));
    py::capsule base(owned, [](void* p) { delete static_cast<FloatImage*>(p); });
    const py::ssize_t channels = static_cast<py::ssize_t>(owned->channels.size());
    const py::ssize_t h = owned->window.empty() ? 0 : owned->window.height();
    const py::ssize_t w = owned->window.empty() ? 0 : owned->window.width();
    const py::ssize_t f = sizeof(float);
    if (squeeze && channels == 1)
        return py::array_t<float>({h, w}, {w * f, f}, owned->pixels.data(), base);
    return py::array_t<float>({channels, h, w}, {h * w * f, w * f, f}, owned->pixels.data(), base);
}

FloatArray as_float_2d(py::handle value, const char* what) {
    auto array = FloatArray::ensure(value);
    if (!array) {
        PyErr_Clear();
        throw py::type_error(std::string(what) + ": expected a 2-D array of numbers, got " +
                             repr_of(py::type::handle_of(value)));
    }
    if (array.ndim() != 2)
        throw py::value_error(std::string(what) + ": expected a 2-D array (height, width), got " +
                              std::to_string(array.ndim()) + "-D");
    return array;
}

}  // namespace cryptomatte::python
