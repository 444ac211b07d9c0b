#include "model/pixel_readout.h"

#include <fmt/format.h>

namespace cryptomatte::viewer {

std::string rank_label(const RankSample& rank) {
    if (rank.id == kBackgroundId) return "(background)";
    if (rank.names.empty()) return format_float_id(rank.id);
    std::string out;
    for (const std::string& name : rank.names) out += (out.empty() ? "" : " | ") + name;
    return out;
}

std::string PixelReadout::text(const FitName& fit_name) const {
    std::string out = fmt::format("pixel ({}, {})", x, y);
    if (!inside_display) return out + "  outside the image";
    if (!channels.empty()) {
        out += '\n';
        for (std::size_t i = 0; i < channels.size(); ++i)
            out += fmt::format("{}{} {:.4f}", i ? "  " : "", channels[i].first, channels[i].second);
    }
    if (!inside_data) return out + "\noutside the data window";
    if (!decoded) return out + "\nranks still loading";
    if (matte) out += fmt::format("\nmatte {:.4f}", *matte);
    for (const RankSample& r : ranks) {
        if (r.empty())
            out += fmt::format("\nrank {}  (empty)", r.rank);
        else {
            const std::string prefix = fmt::format("rank {}  {}  {:.4f}  ", r.rank, id_to_hex(r.id), r.coverage);
            const bool named = r.id != kBackgroundId && !r.names.empty();
            out += "\n" + prefix + (named && fit_name ? fit_name(prefix, rank_label(r)) : rank_label(r));
        }
    }
    return out;
}

}  // namespace cryptomatte::viewer
