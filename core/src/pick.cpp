#include <cryptomatte/pick.h>

#include "exr/rank_reader.h"
#include "type_name.h"

namespace cryptomatte {

int nuke_to_display_y(const Box& display_window, int nuke_y) noexcept {
    return display_window.ymax - (nuke_y - display_window.ymin);
}

namespace {

// Every rank at one pixel, from where its IDs and coverages lie.
template <typename IdAt, typename CoverageAt>
std::vector<RankSample> samples(std::size_t rank_count, const Manifest& manifest, IdAt id_at, CoverageAt coverage_at) {
    std::vector<RankSample> out;
    for (std::size_t r = 0; r < rank_count; ++r) {
        RankSample sample;
        sample.rank = static_cast<int>(r);
        sample.id = id_at(r);
        sample.coverage = coverage_at(r);
        for (std::string_view name : manifest.names_for(sample.id)) sample.names.emplace_back(name);
        out.push_back(std::move(sample));
    }
    return out;
}

}  // namespace

PickResult pick(const CryptomatteFile& file, const CryptomatteType& type, int x, int y) {
    require_usable(file, type);
    PickResult result;
    result.x = x;
    result.y = y;
    result.inside_display_window = type.display_window.contains(x, y);
    result.inside_data_window = type.data_window.contains(x, y);
    if (!result.inside_data_window) return result;

    detail::RankReader reader(file, type, 1);  // one row: a thread of its own would cost more
    reader.read(y, y);
    const int column = x - reader.xmin();
    result.ranks = samples(
        reader.rank_count(), *type.manifest, [&](std::size_t r) { return id_from_float(reader.ids(r, y)[column]); },
        [&](std::size_t r) { return reader.coverages(r, y)[column]; });
    return result;
}

PickResult pick(const RankImage& ranks, const Manifest& manifest, int x, int y) {
    PickResult result;
    result.x = x;
    result.y = y;
    result.inside_display_window = ranks.display_window().contains(x, y);
    result.inside_data_window = ranks.window().contains(x, y);
    if (!result.inside_data_window) return result;
    result.ranks = samples(
        ranks.rank_count(), manifest, [&](std::size_t r) { return ranks.id_at(x, y, r); },
        [&](std::size_t r) { return ranks.coverage_at(x, y, r); });
    return result;
}

}  // namespace cryptomatte
