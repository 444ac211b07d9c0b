#include <cryptomatte/render/ranking.h>

#include <algorithm>

namespace cryptomatte::render {

void sort_by_rank(std::vector<IdWeight>& entries) {
    std::sort(entries.begin(), entries.end(), [](const IdWeight& a, const IdWeight& b) {
        return a.weight > b.weight || (a.weight == b.weight && a.id < b.id);
    });
}

double write_ranks(std::vector<IdWeight>& entries, double total, bool empty_is_background,
                   RankImage& out, std::size_t at) {
    if (!(total > 0.0)) {
        if (empty_is_background && out.rank_count() > 0) {
            out.ids(0)[at] = id_to_float(kBackgroundId);
            out.coverages(0)[at] = 1.0f;
        }
        return 0.0;
    }
    sort_by_rank(entries);
    const std::size_t kept = std::min(entries.size(), out.rank_count());
    for (std::size_t r = 0; r < kept; ++r) {
        out.ids(r)[at] = id_to_float(entries[r].id);
        out.coverages(r)[at] = static_cast<float>(entries[r].weight / total);
    }
    double dropped = 0.0;
    for (std::size_t r = kept; r < entries.size(); ++r) dropped += entries[r].weight;
    return dropped / total;
}

}  // namespace cryptomatte::render
