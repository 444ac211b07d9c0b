#include "rank_report.h"

#include <fmt/format.h>

namespace cryptomatte::cli {

std::string rank_report(const RepackedType& t, bool reordered) {
    std::string line = fmt::format("{} ranks", t.ranks_out);
    if (t.ranks_out != t.ranks_in) line += fmt::format(" of {}", t.ranks_in);
    if (reordered) line += fmt::format(", {} pixels reordered", t.reordered_pixels);
    if (!t.sidecar.empty()) line += fmt::format(", manifest in {} ({} names)", t.sidecar.string(), t.names);
    else if (t.names > 0) line += fmt::format(", manifest embedded ({} names)", t.names);
    else line += ", no manifest";
    if (t.dropped_pixels > 0 || t.ranks_out < t.ranks_in) {
        if (t.dropped_pixels == 0) line += "; no coverage dropped";
        else
            line += fmt::format("; dropped coverage {:.6g} over {} pixels, at most {:.6g} in one pixel and {:.6g} of "
                                "one name (at {},{})",
                                t.dropped_coverage, t.dropped_pixels, t.dropped_pixel_max, t.dropped_id_max,
                                t.dropped_id_max_at ? t.dropped_id_max_at->first : 0,
                                t.dropped_id_max_at ? t.dropped_id_max_at->second : 0);
    }
    if (t.dropped_non_finite > 0)
        line += fmt::format("; {} dropped ranks of NaN or infinite coverage left out", t.dropped_non_finite);
    return line;
}

}  // namespace cryptomatte::cli
