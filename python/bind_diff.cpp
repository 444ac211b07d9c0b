// The semantic diff of two Cryptomatte files (cryptomatte/diff.h): the report `cryptomatte diff
// --json` prints per file, as a dict.
#include "bindings.h"

#include <cryptomatte/diff.h>
#include <cryptomatte/file.h>

#include <pybind11/stl/filesystem.h>

namespace cryptomatte::python {

namespace {

py::object diff_dict(const CryptomatteFile& a, const CryptomatteFile& b, const std::string& type,
                     const std::string& select, const DiffThresholds& thresholds,
                     const std::optional<BoxTuple>& region, int threads) {
    DiffOptions options;
    options.type = type;
    options.selection = select;
    options.thresholds = thresholds;
    options.region = to_box(region);
    std::string json;
    Warnings warnings;
    {
        py::gil_scoped_release release;
        const DiffReport report = diff(a, b, options, threads);
        json = to_json(report);
        warnings = report.warnings;
    }
    issue_warnings(warnings);
    return py::module_::import("json").attr("loads")(json);
}

}  // namespace

void bind_diff(py::module_& m) {
    const auto thresholds = [](double warn, double fail, double warn_percent, double fail_percent, std::optional<double> hard_warn,
                               std::optional<double> hard_fail) {
        DiffThresholds t;
        t.warn = warn;
        t.fail = fail;
        t.warn_percent = warn_percent;
        t.fail_percent = fail_percent;
        if (hard_warn) t.hard_warn = *hard_warn;
        if (hard_fail) t.hard_fail = *hard_fail;
        return t;
    };
    const char* doc =
        "Compares the mattes of two Cryptomatte files name by name (rank order, rank count, channel "
        "layout and compression do not matter) and returns the report as a dict, the form "
        "`cryptomatte diff --json` prints per file: {'a', 'b', 'verdict' ('pass', 'warn', 'fail'), "
        "'types': [{'type', 'verdict', 'names': [{'name', 'max_abs', 'mean_abs', 'pixels_over_fail', "
        "...}], 'totals', 'only_in_a', 'only_in_b', 'manifest_differences', 'structure'}], ...}. "
        "`type`: one type (default every type both hold); `select`: a matte list; thresholds as "
        "OpenImageIO's idiff (docs/cli.md); `region`: (xmin, ymin, xmax, ymax), inclusive display "
        "coordinates, the pixels compared (default the union of the display windows).";
    m.def(
        "diff",
        [thresholds](const CryptomatteFile& a, const CryptomatteFile& b, const std::string& type, const std::string& select,
                     double warn, double fail, double warn_percent, double fail_percent, std::optional<double> hard_warn,
                     std::optional<double> hard_fail, const std::optional<BoxTuple>& region, int threads) {
            return diff_dict(a, b, type, select, thresholds(warn, fail, warn_percent, fail_percent, hard_warn, hard_fail),
                             region, threads);
        },
        py::arg("a"), py::arg("b"), py::arg("type") = "", py::arg("select") = "", py::arg("warn") = 1e-6,
        py::arg("fail") = 1e-6, py::arg("warn_percent") = 0.0, py::arg("fail_percent") = 0.0,
        py::arg("hard_warn") = py::none(), py::arg("hard_fail") = py::none(), py::arg("region") = py::none(),
        py::arg("threads") = 0, doc);
    m.def(
        "diff",
        [thresholds](const std::filesystem::path& a, const std::filesystem::path& b, const std::string& type,
                     const std::string& select, double warn, double fail, double warn_percent, double fail_percent,
                     std::optional<double> hard_warn, std::optional<double> hard_fail,
                     const std::optional<BoxTuple>& region, int threads) {
            const CryptomatteFile fa = CryptomatteFile::open(a);
            const CryptomatteFile fb = CryptomatteFile::open(b);
            return diff_dict(fa, fb, type, select, thresholds(warn, fail, warn_percent, fail_percent, hard_warn, hard_fail),
                             region, threads);
        },
        py::arg("a"), py::arg("b"), py::arg("type") = "", py::arg("select") = "", py::arg("warn") = 1e-6,
        py::arg("fail") = 1e-6, py::arg("warn_percent") = 0.0, py::arg("fail_percent") = 0.0,
        py::arg("hard_warn") = py::none(), py::arg("hard_fail") = py::none(), py::arg("region") = py::none(),
        py::arg("threads") = 0,
        "The same for two paths.");
}

}  // namespace cryptomatte::python
