#include <cryptomatte/diff.h>

#include <cryptomatte/extract.h>
#include <cryptomatte/matte.h>
#include <cryptomatte/matte_list.h>
#include <cryptomatte/parallel.h>

#include "exr/compression.h"
#include "exr/rank_reader.h"
#include "layers.h"
#include "nodes/decrypt_channels.h"
#include "output/protected_outputs.h"
#include "type_name.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <unordered_map>

namespace cryptomatte {

const char* to_string(DiffVerdict verdict) noexcept {
    switch (verdict) {
        case DiffVerdict::Pass: return "pass";
        case DiffVerdict::Warn: return "warn";
        case DiffVerdict::Fail: return "fail";
    }
    return "pass";
}

std::size_t TypeDiff::differing_names() const noexcept {
    return static_cast<std::size_t>(std::count_if(
        names.begin(), names.end(), [](const CoverageDiff& n) { return n.verdict != DiffVerdict::Pass; }));
}

namespace {

// What is compared: a name (with the ID it has in each file) or an ID no manifest names.
struct Subject {
    std::string name;
    std::optional<Id> id_a;
    std::optional<Id> id_b;
    bool in_a = false;  // named by A's manifest
    bool in_b = false;
    bool named = true;
};

// An ID no manifest names, compared as itself in both files.
Subject unnamed_subject(Id id) {
    Subject s;
    s.name = format_float_id(id);  // "<3.36000126251e-27>", as a matte list writes it
    s.id_a = id;
    s.id_b = id;
    s.named = false;
    return s;
}

// The subjects one ID feeds, in one file: a span of subject indices.
struct Hit {
    const std::uint32_t* subjects = nullptr;
    std::uint32_t count = 0;
};

// ID -> subjects, for one file. Two names may share an ID (a hash collision): both get it.
class SubjectLookup {
public:
    void build(const std::unordered_map<Id, std::vector<std::uint32_t>>& lists) {
        for (const auto& [id, subjects] : lists) {
            auto& stored = storage_.emplace_back(subjects);
            hits_.emplace(id, Hit{stored.data(), static_cast<std::uint32_t>(stored.size())});
        }
    }
    const Hit* find(Id id) const {
        const auto it = hits_.find(id);
        return it == hits_.end() ? nullptr : &it->second;
    }

private:
    std::deque<std::vector<std::uint32_t>> storage_;  // stable addresses for the hits
    std::unordered_map<Id, Hit> hits_;
};

// IDs the pixels hold that neither manifest names, found during the pass: each becomes a
// subject "<float>" the first time any thread meets it.
class UnnamedRegistry {
public:
    explicit UnnamedRegistry(std::vector<Subject>& subjects) : subjects_(subjects) {}

    Hit find_or_add(Id id) {
        const std::lock_guard lock(mutex_);
        auto it = index_.find(id);
        if (it == index_.end()) {
            const auto subject = static_cast<std::uint32_t>(subjects_.size());
            subjects_.push_back(unnamed_subject(id));
            it = index_.emplace(id, &slots_.emplace_back(subject)).first;
        }
        return Hit{it->second, 1};
    }

private:
    std::mutex mutex_;
    std::vector<Subject>& subjects_;  // only grown under mutex_, never read during the pass
    std::deque<std::uint32_t> slots_;
    std::unordered_map<Id, const std::uint32_t*> index_;
};

// |a - b|, with NaN on one side as large as can be (a NaN coverage is a difference, never a
// pass) and NaN on both as equal.
double difference(float a, float b) {
    const bool nan_a = std::isnan(a), nan_b = std::isnan(b);
    if (nan_a || nan_b) return nan_a && nan_b ? 0.0 : std::numeric_limits<double>::infinity();
    return std::abs(static_cast<double>(a) - static_cast<double>(b));
}

struct Stats {
    double max_abs = 0.0;
    double sum_abs = 0.0;
    std::size_t over_warn = 0;
    std::size_t over_fail = 0;
    int worst_x = 0;
    int worst_y = 0;
    double sum_a = 0.0;
    double sum_b = 0.0;

    void add(float a, float b, int x, int y, const DiffThresholds& t) {
        sum_a += a;
        sum_b += b;
        const double d = difference(a, b);
        if (d == 0.0) return;
        sum_abs += d;
        if (d > max_abs) {
            max_abs = d;
            worst_x = x;
            worst_y = y;
        }
        if (d > t.warn) ++over_warn;
        if (d > t.fail) ++over_fail;
    }
    // Each thread visits its pixels in row order, so the earliest worst pixel wins ties.
    void merge(const Stats& o) {
        if (o.max_abs > max_abs || (o.max_abs == max_abs && o.max_abs > 0.0 &&
                                    std::pair(o.worst_y, o.worst_x) < std::pair(worst_y, worst_x))) {
            max_abs = o.max_abs;
            worst_x = o.worst_x;
            worst_y = o.worst_y;
        }
        sum_abs += o.sum_abs;
        over_warn += o.over_warn;
        over_fail += o.over_fail;
        sum_a += o.sum_a;
        sum_b += o.sum_b;
    }
};

DiffVerdict verdict_of(const CoverageDiff& d, const DiffThresholds& t) {
    if (d.percent_over_fail > t.fail_percent || d.max_abs > t.hard_fail) return DiffVerdict::Fail;
    if (d.percent_over_warn > t.warn_percent || d.max_abs > t.hard_warn) return DiffVerdict::Warn;
    return DiffVerdict::Pass;
}

CoverageDiff finish(std::string name, const Stats& s, std::size_t pixels, const DiffThresholds& t) {
    CoverageDiff d;
    d.name = std::move(name);
    const double n = pixels ? static_cast<double>(pixels) : 1.0;
    d.max_abs = s.max_abs;
    d.mean_abs = s.sum_abs / n;
    d.pixels_over_warn = s.over_warn;
    d.pixels_over_fail = s.over_fail;
    d.percent_over_warn = 100.0 * static_cast<double>(s.over_warn) / n;
    d.percent_over_fail = 100.0 * static_cast<double>(s.over_fail) / n;
    if (s.max_abs > 0.0) d.worst_pixel = std::pair(s.worst_x, s.worst_y);
    d.sum_a = s.sum_a;
    d.sum_b = s.sum_b;
    d.verdict = verdict_of(d, t);
    return d;
}

DiffVerdict worst(DiffVerdict a, DiffVerdict b) { return std::max(a, b); }

int floor_div(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

std::string box_text(const Box& b) { return fmt::format("{},{} - {},{}", b.xmin, b.ymin, b.xmax, b.ymax); }

std::string suffixes(const CryptomatteType& t) {
    std::vector<std::string> out;
    if (!t.layout.ranks.empty()) {
        out.emplace_back(split_layer_channel(t.layout.ranks[0].id.name).second);
        out.emplace_back(split_layer_channel(t.layout.ranks[0].coverage.name).second);
    }
    if (t.layout.ranks.size() > 1) {
        out.emplace_back(split_layer_channel(t.layout.ranks[1].id.name).second);
        out.emplace_back(split_layer_channel(t.layout.ranks[1].coverage.name).second);
    }
    return fmt::format("{}", fmt::join(out, "/"));
}

std::string parts(const CryptomatteFile& file, const CryptomatteType& t) {
    std::set<int> holding;
    for (const Rank& r : t.layout.ranks) {
        holding.insert(r.id.part);
        holding.insert(r.coverage.part);
    }
    return fmt::format("{} part{}, ranks in part {}", file.part_count(), file.part_count() == 1 ? "" : "s",
                       fmt::join(holding, ", "));
}

std::vector<StructureDifference> structure(const CryptomatteFile& fa, const CryptomatteType& a,
                                           const CryptomatteFile& fb, const CryptomatteType& b) {
    std::vector<StructureDifference> out;
    const auto differ = [&](const char* what, std::string va, std::string vb) {
        if (va != vb) out.push_back({what, std::move(va), std::move(vb)});
    };
    differ("ranks", std::to_string(a.rank_count()), std::to_string(b.rank_count()));
    differ("channel suffixes", suffixes(a), suffixes(b));
    differ("compression", a.compression, b.compression);
    differ("parts", parts(fa, a), parts(fb, b));
    differ("pixel type", a.layout.has_half_ranks ? "half" : "float", b.layout.has_half_ranks ? "half" : "float");
    differ("layers", fmt::format("{}", fmt::join(a.layout.rank_layers, ", ")),
           fmt::format("{}", fmt::join(b.layout.rank_layers, ", ")));
    differ("data window", box_text(a.data_window), box_text(b.data_window));
    differ("display window", box_text(a.display_window), box_text(b.display_window));
    differ("manifest source", to_string(a.manifest_source), to_string(b.manifest_source));
    return out;
}

// The selection's warnings that both files gave (the same code and message): an entry that
// matches in one file only is a difference the report shows, not a warning.
Warnings common_warnings(const Warnings& a, const Warnings& b) {
    Warnings out;
    for (const Warning& w : a)
        if (std::any_of(b.begin(), b.end(), [&](const Warning& o) { return o.code == w.code && o.message == w.message; }))
            out.push_back(w);
    return out;
}

// One side of the pass: a file's reader and the rows of the current block it holds.
struct Side {
    const CryptomatteType& type;
    const SubjectLookup& lookup;
    const SubjectLookup& other;  // the other file's: an ID it names is not "unnamed"
    detail::RankReader reader;
    int y0 = 0;  // rows of the block this side holds; y1 < y0 when none
    int y1 = -1;

    Side(const CryptomatteFile& file, const CryptomatteType& t, const SubjectLookup& mine,
         const SubjectLookup& theirs, int threads)
        : type(t), lookup(mine), other(theirs), reader(file, t, threads) {}

    void read(int block0, int block1) {
        y0 = std::max(block0, type.data_window.ymin);
        y1 = std::min(block1, type.data_window.ymax);
        if (y0 <= y1) reader.read(y0, y1);
    }
    bool holds(int x, int y) const noexcept {
        return y >= y0 && y <= y1 && x >= type.data_window.xmin && x <= type.data_window.xmax;
    }
};

// A thread's own state: stats per subject, and its caches.
struct ThreadTally {
    std::vector<Stats> stats;
    Stats totals;
    std::size_t unsorted_a = 0;
    std::size_t unsorted_b = 0;
    std::unordered_map<Id, Hit> unnamed;  // this thread's view of the registry
    struct Entry {
        std::uint32_t subject;
        float a;
        float b;
    };
    std::vector<Entry> entries;
};

class TypeComparison {
public:
    TypeComparison(const CryptomatteFile& fa, const CryptomatteType& ta, const CryptomatteFile& fb,
                   const CryptomatteType& tb, const DiffOptions& options, Warnings& warnings)
        : fa_(fa), fb_(fb), ta_(ta), tb_(tb), options_(options), registry_(subjects_) {
        result_.type = ta.name();
        result_.region = ta.display_window.united(tb.display_window);
        if (options.region) result_.region = result_.region.intersect(*options.region);
        result_.pixels = result_.region.empty() ? 0 : static_cast<std::size_t>(result_.region.width()) *
                                                          static_cast<std::size_t>(result_.region.height());
        result_.structure = structure(fa, ta, fb, tb);
        choose_subjects(warnings);
    }

    TypeDiff run(int threads) {
        if (options_.image) {
            result_.image = FloatImage(result_.region, result_.region, {"max_abs", "name"});
            best_subjects_.assign(result_.image.plane_size(), -1);
        }
        std::vector<ThreadTally> slots(static_cast<std::size_t>(thread_count(threads)));
        for (ThreadTally& s : slots) s.stats.resize(subjects_.size());
        if (!result_.region.empty()) pass(slots, threads);
        report(slots);
        return std::move(result_);
    }

private:
    void choose_subjects(Warnings& warnings) {
        const Manifest& ma = *ta_.manifest;
        const Manifest& mb = *tb_.manifest;
        std::optional<IdSet> set_a, set_b;
        if (!options_.selection.empty()) {
            const MatteList list = MatteList::parse(options_.selection, {fa_.path().string(), ta_.name()});
            Warnings wa, wb;
            set_a = list.resolve(&ma, &wa, {fa_.path().string(), ta_.name()});
            set_b = list.resolve(&mb, &wb, {fb_.path().string(), tb_.name()});
            for (Warning& w : common_warnings(wa, wb)) warnings.push_back(std::move(w));
        }
        std::map<std::string, Subject> by_name;
        for (const ManifestEntry& e : ma.entries())
            if (!set_a || set_a->count(e.id)) {
                Subject& s = by_name[e.name];
                if (s.in_a) continue;  // a name seen before keeps its first ID
                s.name = e.name;
                s.id_a = e.id;
                s.in_a = true;
            }
        for (const ManifestEntry& e : mb.entries())
            if (!set_b || set_b->count(e.id)) {
                Subject& s = by_name[e.name];
                if (s.in_b) continue;
                s.name = e.name;
                s.id_b = e.id;
                s.in_b = true;
            }
        for (auto& [name, s] : by_name) {
            if (!s.id_a) s.id_a = s.id_b;  // a name's ID is its hash: look for it in the other file
            if (!s.id_b) s.id_b = s.id_a;
            if (s.in_a && !s.in_b) result_.only_in_a.push_back(name);
            if (s.in_b && !s.in_a) result_.only_in_b.push_back(name);
            if (s.in_a && s.in_b && *s.id_a != *s.id_b) result_.manifest_differences.push_back({name, *s.id_a, *s.id_b});
            subjects_.push_back(std::move(s));
        }
        if (set_a) {
            // <float> entries, and names hashed for lack of a manifest entry: compared by ID.
            std::set<Id> ids(set_a->begin(), set_a->end());
            ids.insert(set_b->begin(), set_b->end());
            std::set<Id> named;
            for (const Subject& s : subjects_) {
                named.insert(*s.id_a);
                named.insert(*s.id_b);
            }
            for (Id id : ids)
                if (!named.count(id)) subjects_.push_back(unnamed_subject(id));
        }
        std::unordered_map<Id, std::vector<std::uint32_t>> a, b;
        for (std::uint32_t i = 0; i < subjects_.size(); ++i) {
            a[*subjects_[i].id_a].push_back(i);
            b[*subjects_[i].id_b].push_back(i);
        }
        lookup_a_.build(a);
        lookup_b_.build(b);
    }

    // The subjects `id` feeds in one file. Without a selection, an ID neither manifest names
    // becomes a subject of its own.
    Hit resolve(const Side& side, ThreadTally& slot, Id id) {
        if (const Hit* hit = side.lookup.find(id)) return *hit;
        if (!options_.selection.empty() || side.other.find(id)) return {};
        if (const auto it = slot.unnamed.find(id); it != slot.unnamed.end()) return it->second;
        const Hit hit = registry_.find_or_add(id);
        slot.unnamed.emplace(id, hit);
        return hit;
    }

    // Adds the samples of `side` at (x, y) to the pixel's entries, as a or b; true when its
    // ranks are not in descending coverage order.
    template <bool IsA>
    bool gather(Side& side, ThreadTally& slot, int x, int y, float& total, std::vector<Id>& last_id,
                std::vector<Hit>& last_hit) {
        const int column = x - side.reader.xmin();
        bool unsorted = false;
        float previous = 0.0f;
        for (std::size_t r = 0; r < side.reader.rank_count(); ++r) {
            const float coverage = side.reader.coverages(r, y)[column];
            if (r > 0 && coverage > previous) unsorted = true;
            previous = coverage;
            const Id id = id_from_float(side.reader.ids(r, y)[column]);
            if (id == 0) continue;  // an unused rank
            if (id != last_id[r]) {
                last_id[r] = id;
                last_hit[r] = resolve(side, slot, id);
            }
            const Hit& hit = last_hit[r];
            if (hit.count == 0) continue;
            total += coverage;
            for (std::uint32_t k = 0; k < hit.count; ++k) {
                const std::uint32_t subject = hit.subjects[k];
                auto it = std::find_if(slot.entries.begin(), slot.entries.end(),
                                       [&](const ThreadTally::Entry& e) { return e.subject == subject; });
                if (it == slot.entries.end()) it = slot.entries.insert(slot.entries.end(), {subject, 0.0f, 0.0f});
                (IsA ? it->a : it->b) += coverage;
            }
        }
        return unsorted;
    }

    void pass(std::vector<ThreadTally>& slots, int threads) {
        const Box& region = result_.region;
        Side a(fa_, ta_, lookup_a_, lookup_b_, threads);
        Side b(fb_, tb_, lookup_b_, lookup_a_, threads);
        // Blocks aligned to A's chunks (B's too, when their data windows start on the same row).
        const int block_rows = std::max({64, detail::lines_per_chunk(ta_.compression), detail::lines_per_chunk(tb_.compression)});
        const int anchor = ta_.data_window.ymin;
        const DiffThresholds& t = options_.thresholds;
        for (int y0 = region.ymin; y0 <= region.ymax;) {
            const int y1 = std::min(region.ymax, anchor + (floor_div(y0 - anchor, block_rows) + 1) * block_rows - 1);
            a.read(y0, y1);
            b.read(y0, y1);
            if (a.y0 <= a.y1 || b.y0 <= b.y1)
                parallel_chunks(y0, y1 + 1, 4, threads, [&](int from, int to, int s) {
                    ThreadTally& slot = slots[static_cast<std::size_t>(s)];
                    std::vector<Id> last_a(a.reader.rank_count(), 0), last_b(b.reader.rank_count(), 0);
                    std::vector<Hit> hit_a(a.reader.rank_count()), hit_b(b.reader.rank_count());
                    for (int y = from; y < to; ++y)
                        for (int x = region.xmin; x <= region.xmax; ++x) {
                            const bool in_a = a.holds(x, y);
                            const bool in_b = b.holds(x, y);
                            if (!in_a && !in_b) continue;
                            slot.entries.clear();
                            float total_a = 0.0f, total_b = 0.0f;
                            if (in_a && gather<true>(a, slot, x, y, total_a, last_a, hit_a)) ++slot.unsorted_a;
                            if (in_b && gather<false>(b, slot, x, y, total_b, last_b, hit_b)) ++slot.unsorted_b;
                            slot.totals.add(total_a, total_b, x, y, t);
                            double best = 0.0;
                            std::int32_t best_subject = -1;
                            for (const ThreadTally::Entry& e : slot.entries) {
                                if (e.subject >= slot.stats.size()) slot.stats.resize(e.subject + 1);
                                slot.stats[e.subject].add(e.a, e.b, x, y, t);
                                const double d = difference(e.a, e.b);
                                if (d > best) {
                                    best = d;
                                    best_subject = static_cast<std::int32_t>(e.subject);
                                }
                            }
                            if (options_.image && best_subject >= 0) {
                                const std::size_t i = result_.image.index(x, y);
                                result_.image.plane(0)[i] = static_cast<float>(best);
                                best_subjects_[i] = best_subject;
                            }
                        }
                });
            y0 = y1 + 1;
        }
    }

    void report(std::vector<ThreadTally>& slots) {
        std::vector<Stats> stats(subjects_.size());
        Stats totals;
        std::size_t unsorted_a = 0, unsorted_b = 0;
        for (const ThreadTally& s : slots) {
            for (std::size_t i = 0; i < s.stats.size(); ++i) stats[i].merge(s.stats[i]);
            totals.merge(s.totals);
            unsorted_a += s.unsorted_a;
            unsorted_b += s.unsorted_b;
        }
        if (unsorted_a != unsorted_b)
            result_.structure.push_back({"unsorted ranks", fmt::format("{} pixels", unsorted_a),
                                         fmt::format("{} pixels", unsorted_b)});
        // Names sorted, then the unnamed IDs by ID.
        std::vector<std::uint32_t> order(subjects_.size());
        for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
        std::sort(order.begin(), order.end(), [&](std::uint32_t x, std::uint32_t y) {
            const Subject& a = subjects_[x];
            const Subject& b = subjects_[y];
            if (a.named != b.named) return a.named;
            return a.named ? a.name < b.name : *a.id_a < *b.id_a;
        });
        std::vector<std::int32_t> rank_of(subjects_.size());
        const DiffThresholds& t = options_.thresholds;
        for (std::uint32_t i = 0; i < order.size(); ++i) {
            const Subject& s = subjects_[order[i]];
            CoverageDiff d = finish(s.name, stats[order[i]], result_.pixels, t);
            d.id_a = s.id_a;
            d.id_b = s.id_b;
            result_.verdict = worst(result_.verdict, d.verdict);
            result_.names.push_back(std::move(d));
            rank_of[order[i]] = static_cast<std::int32_t>(i);
        }
        result_.totals = finish("(total)", totals, result_.pixels, t);
        result_.verdict = worst(result_.verdict, result_.totals.verdict);
        if (!result_.only_in_a.empty() || !result_.only_in_b.empty() || !result_.manifest_differences.empty())
            result_.verdict = worst(result_.verdict, DiffVerdict::Warn);
        // Subject numbers kept as integers through the pass, so the index is exact however many
        // names there are (floats hold integers exactly only up to 2^24).
        if (options_.image) {
            float* names = result_.image.plane(1);
            for (std::size_t i = 0; i < best_subjects_.size(); ++i)
                names[i] = best_subjects_[i] < 0 ? -1.0f : static_cast<float>(rank_of[static_cast<std::size_t>(best_subjects_[i])]);
            best_subjects_ = {};
        }
    }

    const CryptomatteFile& fa_;
    const CryptomatteFile& fb_;
    const CryptomatteType& ta_;
    const CryptomatteType& tb_;
    const DiffOptions& options_;
    std::vector<Subject> subjects_;
    SubjectLookup lookup_a_;
    SubjectLookup lookup_b_;
    UnnamedRegistry registry_;
    TypeDiff result_;
    std::vector<std::int32_t> best_subjects_;  // with DiffOptions::image: per pixel, during the pass
};

std::string type_list(const CryptomatteFile& file) {
    std::vector<std::string> names;
    for (const CryptomatteType& t : file.types()) names.push_back(t.name());
    return fmt::format("{}", fmt::join(names, ", "));
}

}  // namespace

DiffReport diff(const CryptomatteFile& a, const CryptomatteFile& b, const DiffOptions& options, int threads) {
    DiffReport report;
    report.a = a.path();
    report.b = b.path();
    std::vector<std::pair<const CryptomatteType*, const CryptomatteType*>> pairs;
    if (!options.type.empty()) {
        const CryptomatteType& ta = a.type(options.type);
        pairs.emplace_back(&ta, &b.type(ta.name()));
    } else {
        for (const CryptomatteType& t : a.types()) {
            if (const CryptomatteType* other = b.find_type(t.name())) pairs.emplace_back(&t, other);
            else report.types_only_in_a.push_back(t.name());
        }
        for (const CryptomatteType& t : b.types())
            if (!a.find_type(t.name())) report.types_only_in_b.push_back(t.name());
        if (pairs.empty())
            throw Error(a.path().string(), "",
                        fmt::format("no Cryptomatte type is in both files: this file has {}; {} has {}", type_list(a),
                                    b.path().string(), type_list(b)));
    }
    for (const Warning& w : a.warnings()) report.warnings.push_back(w);
    for (const Warning& w : b.warnings()) report.warnings.push_back(w);
    for (const auto& [ta, tb] : pairs) {
        require_usable(a, *ta);
        require_usable(b, *tb);
        for (const Warning& w : ta->warnings) report.warnings.push_back(w);
        for (const Warning& w : tb->warnings) report.warnings.push_back(w);
        TypeComparison comparison(a, *ta, b, *tb, options, report.warnings);
        report.types.push_back(comparison.run(threads));
        report.verdict = worst(report.verdict, report.types.back().verdict);
    }
    if (!report.types_only_in_a.empty() || !report.types_only_in_b.empty())
        report.verdict = worst(report.verdict, DiffVerdict::Warn);
    return report;
}

FloatImage diff_image(const CryptomatteFile& a, const CryptomatteFile& b, const TypeDiff& type,
                      const CoverageDiff& name, int threads) {
    if (!name.id_a || !name.id_b)
        throw Error(a.path().string(), type.type, fmt::format("{} has no ID to draw a difference of", name.name));
    FloatImage in_a = compute_matte(a, a.type(type.type), IdSet{*name.id_a}, {}, type.region, threads);
    const FloatImage in_b = compute_matte(b, b.type(type.type), IdSet{*name.id_b}, {}, type.region, threads);
    in_a.display_window = type.region;
    for (std::size_t i = 0; i < in_a.pixels.size(); ++i) in_a.pixels[i] = std::abs(in_a.pixels[i] - in_b.pixels[i]);
    return in_a;
}

std::vector<std::filesystem::path> write_diff(const CryptomatteFile& a, const CryptomatteFile& b,
                                              const DiffReport& report, const std::filesystem::path& output,
                                              const WriteOptions& write, int threads) {
    WriteOptions protecting = write;
    for (const TypeDiff& t : report.types) {
        protecting = protecting_inputs(a, a.type(t.type), std::move(protecting));
        protecting = protecting_inputs(b, b.type(t.type), std::move(protecting));
    }
    const bool several = report.types.size() > 1;
    if (is_per_channel_pattern(output)) {
        check_output_format(output, "diff", {1});
        std::vector<std::pair<std::filesystem::path, std::pair<const TypeDiff*, const CoverageDiff*>>> files;
        for (const TypeDiff& t : report.types) {
            std::vector<std::pair<std::string, Id>> named;
            std::vector<const CoverageDiff*> differing;
            for (const CoverageDiff& d : t.names)
                if (d.verdict != DiffVerdict::Pass) {
                    named.emplace_back(d.name, *d.id_a);
                    differing.push_back(&d);
                }
            const std::vector<NamedStem> stems = unique_stems(named);
            for (std::size_t i = 0; i < stems.size(); ++i) {
                const std::string stem = several ? sanitize_channel_name(t.type) + "_" + stems[i].stem : stems[i].stem;
                files.push_back({output_for_stem(output, stem), {&t, differing[i]}});
            }
        }
        for (const auto& [path, what] : files) check_output_path(path, protecting);
        std::vector<std::filesystem::path> written;
        for (const auto& [path, what] : files) {
            FloatImage image = diff_image(a, b, *what.first, *what.second, threads);
            image.metadata["cryptomatteDiff/name"] = what.second->name;
            image.metadata["cryptomatteDiff/layer"] = what.first->type;
            write_image(path, image, protecting, threads);
            written.push_back(path);
        }
        return written;
    }

    const ImageFormat format = output_format(output);
    check_output_path(output, protecting);
    Box region;
    for (const TypeDiff& t : report.types) {
        if (t.image.pixels.empty() && !t.region.empty())
            throw Error(output.string(), t.type, "the report has no diff image (DiffOptions::image)");
        region = region.united(t.region);
    }
    FloatImage image;
    if (format == ImageFormat::Png) {
        image = FloatImage(region, region, {"Y"});
        for (const TypeDiff& t : report.types)
            for (int y = t.region.ymin; y <= t.region.ymax; ++y)
                for (int x = t.region.xmin; x <= t.region.xmax; ++x) {
                    float& v = image.plane(0)[image.index(x, y)];
                    v = std::max(v, t.image.at(x, y, 0));
                }
    } else {
        image = FloatImage(region, region, {});
        for (const TypeDiff& t : report.types)
            for (std::size_t c = 0; c < t.image.channels.size(); ++c) {
                float* plane = image.channel(several ? t.type + "." + t.image.channels[c] : t.image.channels[c]);
                if (t.image.channels[c] == "name") std::fill_n(plane, image.plane_size(), -1.0f);  // outside the type
                for (int y = t.region.ymin; y <= t.region.ymax; ++y)
                    std::copy_n(t.image.plane(c) + t.image.index(t.region.xmin, y), t.region.width(),
                                plane + image.index(t.region.xmin, y));
            }
    }
    image.metadata["cryptomatteDiff/a"] = report.a.string();
    image.metadata["cryptomatteDiff/b"] = report.b.string();
    write_image(output, image, protecting, threads);
    return {output};
}

namespace {

nlohmann::ordered_json coverage_json(const CoverageDiff& d) {
    nlohmann::ordered_json j;
    j["name"] = d.name;
    if (d.id_a) j["id_a"] = id_to_hex(*d.id_a);
    if (d.id_b) j["id_b"] = id_to_hex(*d.id_b);
    j["verdict"] = to_string(d.verdict);
    j["max_abs"] = d.max_abs;
    j["mean_abs"] = d.mean_abs;
    j["pixels_over_warn"] = d.pixels_over_warn;
    j["pixels_over_fail"] = d.pixels_over_fail;
    j["percent_over_warn"] = d.percent_over_warn;
    j["percent_over_fail"] = d.percent_over_fail;
    j["worst_pixel"] = d.worst_pixel ? nlohmann::ordered_json::array({d.worst_pixel->first, d.worst_pixel->second})
                                     : nlohmann::ordered_json();
    j["sum_a"] = d.sum_a;
    j["sum_b"] = d.sum_b;
    return j;
}

}  // namespace

std::string to_json(const DiffReport& report) {
    nlohmann::ordered_json types = nlohmann::ordered_json::array();
    for (const TypeDiff& t : report.types) {
        nlohmann::ordered_json names = nlohmann::ordered_json::array();
        for (const CoverageDiff& d : t.names) names.push_back(coverage_json(d));
        nlohmann::ordered_json manifest = nlohmann::ordered_json::array();
        for (const ManifestDifference& m : t.manifest_differences)
            manifest.push_back({{"name", m.name}, {"id_a", id_to_hex(m.id_a)}, {"id_b", id_to_hex(m.id_b)}});
        nlohmann::ordered_json structure = nlohmann::ordered_json::array();
        for (const StructureDifference& s : t.structure) structure.push_back({{"what", s.what}, {"a", s.a}, {"b", s.b}});
        types.push_back({{"type", t.type},
                         {"verdict", to_string(t.verdict)},
                         {"region", {t.region.xmin, t.region.ymin, t.region.xmax, t.region.ymax}},
                         {"pixels", t.pixels},
                         {"differing_names", t.differing_names()},
                         {"names", names},
                         {"totals", coverage_json(t.totals)},
                         {"only_in_a", t.only_in_a},
                         {"only_in_b", t.only_in_b},
                         {"manifest_differences", manifest},
                         {"structure", structure}});
    }
    nlohmann::ordered_json warnings = nlohmann::ordered_json::array();
    for (const Warning& w : report.warnings)
        warnings.push_back({{"file", w.file}, {"type", w.type}, {"code", w.code}, {"message", w.message}});
    const nlohmann::ordered_json j = {{"a", report.a.string()},
                                      {"b", report.b.string()},
                                      {"verdict", to_string(report.verdict)},
                                      {"types", types},
                                      {"types_only_in_a", report.types_only_in_a},
                                      {"types_only_in_b", report.types_only_in_b},
                                      {"warnings", warnings}};
    // Names and paths are bytes: invalid UTF-8 becomes U+FFFD rather than failing the report.
    return j.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

}  // namespace cryptomatte
