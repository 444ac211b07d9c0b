// Shared pieces of the `cryptomatte` Python module: one bind_* function per concept, and the
// conversions every concept needs (boxes, IDs, numpy arrays, warnings). The module is a
// thin host over cryptomatte::core: it converts arguments and results, and computes nothing
// core already does.
#pragma once

#include <cryptomatte/error.h>
#include <cryptomatte/id.h>
#include <cryptomatte/image.h>
#include <cryptomatte/matte_list.h>
#include <cryptomatte/writer.h>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>
#include <tuple>

namespace cryptomatte::python {

namespace py = pybind11;

void bind_errors(py::module_& m);
void bind_ids(py::module_& m);
void bind_selection(py::module_& m);  // Manifest, MatteList, wildcards
void bind_file(py::module_& m);       // File, Type, RankImage, matte, pick
void bind_frame(py::module_& m);      // Frame, LoadedType, load_frame, write_frame
void bind_nodes(py::module_& m);      // Parameters, Node and the four nodes
void bind_diff(py::module_& m);       // diff
void bind_rewrite(py::module_& m);    // prune
void bind_dataset(py::module_& m);    // cryptomatte.dataset: annotate, write

// (xmin, ymin, xmax, ymax), inclusive, display coordinates, y down.
using BoxTuple = std::tuple<int, int, int, int>;
BoxTuple to_tuple(const Box& box);
Box to_box(const BoxTuple& t);
std::optional<Box> to_box(const std::optional<BoxTuple>& t);

// Issues each warning as a cryptomatte.CryptomatteWarning (a UserWarning) with its
// "FILE: TYPE: message" text. Needs the GIL.
void issue_warnings(const Warnings& warnings);

// One ID from Python: an 8-digit hex string (as manifests store it), a float (as pixels
// store it) or an int (the 32 bits). Raises ValueError/TypeError otherwise.
Id id_from_py(py::handle value);
IdSet id_set_from_py(py::handle iterable);

// A MatteList from a str (parsed) or a MatteList object.
// `where`: the file and type the list is for, named in its parse errors.
MatteList matte_list_from_py(py::handle value, const Location& where = {});
// The entry tuple (kind, text, exclude), a cryptomatte.MatteEntry named tuple.
py::object entry_to_py(const MatteEntry& entry);
MatteEntry entry_from_py(py::handle value);

// The image's planes as a float32 array: (channels, h, w), or (h, w) when `squeeze` and
// there is one channel. Takes the pixels over without copying; the array owns them.
py::array image_to_array(FloatImage&& image, bool squeeze);

// The largest result a call hands back as one array: cryptomatte.set_dense_budget_mb(),
// CRYPTOMATTE_DENSE_BUDGET_MB at import, else 4096 MB. A dense result of every name of a large
// file (13 GB for 1,601 names at 1080p) would have the process killed instead of failing.
std::size_t dense_budget_bytes();
void set_dense_budget_mb(double megabytes);
// Raises cryptomatte.Error naming `where` when `bytes` is over the budget: `what` is the result
// asked for ("1601 mattes of 1920x1080"), `way_out` what to call instead.
void check_dense_budget(const Location& where, const std::string& what, double bytes, const std::string& way_out);

// A C-contiguous float32 2-D array (converting other dtypes and layouts).
using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;
FloatArray as_float_2d(py::handle value, const char* what);

}  // namespace cryptomatte::python
