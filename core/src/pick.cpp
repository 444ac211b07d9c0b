#include <cryptomatte/pick.h>

#include "exr/rank_reader.h"
#include "type_name.h"

namespace cryptomatte {

int nuke_to_display_y(const Box& display_window, int nuke_y) noexcept {
    return display_window.ymax - (nuke_y - display_window.ymin);
}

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
    for (std::size_t r = 0; r < reader.rank_count(); ++r) {
        RankSample sample;
        sample.rank = static_cast<int>(r);
        sample.id = id_from_float(reader.ids(r, y)[column]);
        sample.coverage = reader.coverages(r, y)[column];
        for (std::string_view name : type.manifest->names_for(sample.id))
            sample.names.emplace_back(name);
        result.ranks.push_back(std::move(sample));
    }
    return result;
}

}  // namespace cryptomatte
