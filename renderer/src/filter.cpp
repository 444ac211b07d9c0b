#include <cryptomatte/error.h>
#include <cryptomatte/render/filter.h>

#include <fmt/format.h>

namespace cryptomatte::render {

namespace {

constexpr const char* kFilterNames = "box, triangle, gaussian or blackman_harris";

}  // namespace

double default_filter_width(std::string_view type) {
    if (type == "box") return BoxFilter{}.width;
    if (type == "triangle") return TriangleFilter{}.width;
    if (type == "gaussian") return GaussianFilter{}.width;
    if (type == "blackman_harris") return BlackmanHarrisFilter{}.width;
    throw Error(fmt::format("unknown filter '{}'; use {}", type, kFilterNames));
}

Filter make_filter(std::string_view type, double width) {
    default_filter_width(type);  // rejects unknown names
    if (!(width > 0.0) || !std::isfinite(width) || width > 16.0)
        throw Error(fmt::format("filter width {} is out of range (0, 16]", width));
    if (type == "box") return BoxFilter{width};
    if (type == "triangle") return TriangleFilter{width};
    if (type == "gaussian") return GaussianFilter{width};
    return BlackmanHarrisFilter{width};
}

std::string describe(const Filter& filter) {
    struct Namer {
        const char* operator()(const BoxFilter&) const { return "box"; }
        const char* operator()(const TriangleFilter&) const { return "triangle"; }
        const char* operator()(const GaussianFilter&) const { return "gaussian"; }
        const char* operator()(const BlackmanHarrisFilter&) const { return "blackman_harris"; }
    };
    const double width = std::visit([](const auto& k) { return k.width; }, filter);
    return fmt::format("{} {:g}", std::visit(Namer{}, filter), width);
}

}  // namespace cryptomatte::render
