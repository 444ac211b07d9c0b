// bench_viewer: the viewer's targets on generated 6-rank files.
//   (a) picking at 4K, hover readout + Keyer::pick:       target <= 5 ms
//   (b) opening the file to the first image on screen:    target <= 1 s
//   (c) playback of a cached 1920x1080 sequence in the matte and highlight modes: target >= 24 fps
//   (d) the 4K load against the floor (bench/decode_floor: OpenEXR's reader decoding the type's
//       rank channels, 2 threads), whole process: every rank in memory and the matte drawn, and
//       `cryptomatte-viewer --screenshot` from start to the written PNG: targets <= 0.5x
//   (e) with --tree FILE, the manifest tree on a file of many names (bench_tree)
// Not a test: run it by hand (see docs/viewer.md). The file is written once with core's
// write_cryptomatte_exr (ZIP) and reused; pass --regenerate to write it again.
#include "app/image_canvas.h"
#include "app/main_window.h"
#include "app/manifest_panel.h"
#include "model/allocator.h"

#include <cryptomatte/error.h>
#include <cryptomatte/writer.h>

#include <QApplication>
#include <QEventLoop>
#include <QLineEdit>
#include <QScrollBar>
#include <QTreeView>
#include <QTimer>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>
#include <sys/resource.h>
#include <thread>
#include <unistd.h>
#include <vector>

using namespace cryptomatte;
using namespace cryptomatte::viewer;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int kWidth = 3840, kHeight = 2160, kRanks = 6;
constexpr int kPlayWidth = 1920, kPlayHeight = 1080, kPlayFrames = 12;
constexpr int kCellsX = 24, kCellsY = 15;  // 360 objects

double ms_since(Clock::time_point t) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

// CPU time of the whole process (every thread), user + system, in ms: what a load costs
// whatever else the machine is doing.
double cpu_ms() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    auto ms = [](const timeval& t) { return t.tv_sec * 1e3 + t.tv_usec / 1e3; };
    return ms(u.ru_utime) + ms(u.ru_stime);
}

// A grid of 360 objects (160x144 pixels each at 4K), moved `shift` cells along for another
// frame, with soft edges shared between neighbours (ranks 1 and 2) and a sprinkle of small
// deep-rank coverage (ranks 3 to 5), so rank channels compress like a render's rather than
// like a constant.
void write_bench_file(const std::filesystem::path& path, int width = kWidth, int height = kHeight, int shift = 0) {
    const Box box{0, 0, width - 1, height - 1};
    RankImage ranks(box, box, kRanks);
    Manifest manifest;
    std::vector<Id> ids;
    for (int i = 0; i < kCellsX * kCellsY; ++i) {
        const std::string name = fmt::format("/set/object_{:03d}", i);
        ids.push_back(id_from_name(name));
        manifest.add(name, ids.back());
    }
    FloatImage beauty(box, box, {"R", "G", "B", "A"});
    const float cell_w = static_cast<float>(width) / kCellsX,
                cell_h = static_cast<float>(height) / kCellsY;
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const float fx = x / cell_w, fy = y / cell_h;
            const int cx = static_cast<int>(fx), cy = static_cast<int>(fy);
            const float dx = fx - cx - 0.5f, dy = fy - cy - 0.5f;
            const int c = (cy * kCellsX + cx + shift) % (kCellsX * kCellsY);
            const int right = cy * kCellsX + (cx + 1) % kCellsX,
                      below = ((cy + 1) % kCellsY) * kCellsX + cx;
            const float ex = std::max(0.0f, std::abs(dx) - 0.45f) * 10.0f;
            const float ey = std::max(0.0f, std::abs(dy) - 0.45f) * 10.0f;
            float coverage[kRanks] = {1.0f - 0.5f * ex - 0.5f * ey, 0.5f * ex, 0.5f * ey, 0, 0, 0};
            const Id rank_ids[kRanks] = {ids[c],
                                         ids[right],
                                         ids[below],
                                         ids[(c + 7) % 360],
                                         ids[(c + 11) % 360],
                                         ids[(c + 13) % 360]};
            if ((x * 7 + y * 3) % 17 == 0) {
                coverage[3] = 0.01f;
                coverage[4] = 0.005f;
                coverage[5] = 0.002f;
                coverage[0] -= 0.017f;
            }
            const std::size_t i = ranks.index(x, y);
            for (int r = 0; r < kRanks; ++r)
                if (coverage[r] > 0.0f) {
                    ranks.ids(r)[i] = id_to_float(rank_ids[r]);
                    ranks.coverages(r)[i] = coverage[r];
                }
            beauty.plane(0)[i] = 0.05f + 0.6f * static_cast<float>(c % 7) / 7.0f;
            beauty.plane(1)[i] = 0.05f + 0.4f * static_cast<float>(c % 5) / 5.0f + 0.05f * dx;
            beauty.plane(2)[i] = 0.05f + 0.5f * static_cast<float>(y) / height;
            beauty.plane(3)[i] = 1.0f;
        }
    CryptomatteWriteOptions options;
    options.compression = "zip";
    write_cryptomatte_exr(path, {make_loaded_type("CryptoObject", std::move(ranks), std::move(manifest))}, &beauty,
                          options);
}

struct Stats {
    double mean = 0, p50 = 0, p95 = 0, max = 0;
};

Stats stats(std::vector<double> v) {
    Stats s;
    if (v.empty()) return s;
    std::sort(v.begin(), v.end());
    for (double x : v) s.mean += x;
    s.mean /= static_cast<double>(v.size());
    s.p50 = v[v.size() / 2];
    s.p95 = v[std::min(v.size() - 1, v.size() * 95 / 100)];
    s.max = v.back();
    return s;
}

// Times from open() to: the first image painted, the whole frame covered (coarse), every
// rank in memory and painted, and the whole frame (beauty) painted.
struct OpenTimes {
    double first = -1, coarse = -1, ranks = -1, complete = -1;
    double coarse_cpu = -1;  // process CPU ms spent until the coarse frame was painted
};

OpenTimes time_open(MainWindow& window, const QString& path) {
    OpenTimes t;
    const auto start = Clock::now();
    const double cpu_start = cpu_ms();
    QEventLoop loop;
    bool finished = false;
    const auto shown = QObject::connect(window.canvas(), &ImageCanvas::image_shown, [&] {
        const double now = ms_since(start);
        const ImageModel& m = window.model();
        if (m.path() != path.toStdString() || m.state() == ImageModel::State::Empty) return;
        if (t.first < 0) t.first = now;
        if (t.coarse < 0 && (m.coarse() || m.frame())) {
            t.coarse = now;
            t.coarse_cpu = cpu_ms() - cpu_start;
        }
        if (t.ranks < 0 && m.frame()) t.ranks = now;
        if (finished && t.complete < 0) {
            t.complete = now;
            loop.quit();
        }
    });
    const auto done = QObject::connect(&window, &MainWindow::load_finished, [&] {
        finished = true;
        window.canvas()->repaint();  // paint now; image_shown stops the loop
    });
    window.open(path);
    QTimer::singleShot(120000, &loop, &QEventLoop::quit);
    loop.exec();
    QObject::disconnect(shown);
    QObject::disconnect(done);
    return t;
}

// The median seconds a command prints on its last line of stdout (decode_floor), or -1.
double command_seconds(const std::string& command) {
    FILE* pipe = ::popen(command.c_str(), "r");
    if (!pipe) return -1;
    char line[256];
    double seconds = -1;
    while (std::fgets(line, sizeof line, pipe)) seconds = std::atof(line);
    ::pclose(pipe);
    return seconds;
}

// Wall seconds of a whole command, median of `runs`.
double wall_seconds(const std::string& command, int runs) {
    std::vector<double> v;
    for (int i = 0; i < runs; ++i) {
        const auto t = Clock::now();
        if (std::system(command.c_str()) != 0) return -1;
        v.push_back(ms_since(t) / 1000.0);
    }
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

std::string load_average() {
    double load[3] = {};
    if (getloadavg(load, 3) != 3) return "unknown";
    return fmt::format("{:.2f} {:.2f} {:.2f}", load[0], load[1], load[2]);
}

// Milliseconds since this process was started (exec), from /proc (10 ms ticks): the part of
// a whole-process time that comes before main().
double ms_since_process_start() {
    std::FILE* stat = std::fopen("/proc/self/stat", "r");
    std::FILE* uptime = std::fopen("/proc/uptime", "r");
    unsigned long long start_ticks = 0;
    double up = 0;
    bool ok = stat && uptime && std::fscanf(uptime, "%lf", &up) == 1;
    if (ok) {
        // Field 22 is the start time; field 2, the name, is in parentheses and may hold spaces.
        char line[4096] = {};
        ok = std::fgets(line, sizeof line, stat) != nullptr;
        const char* after = ok ? std::strrchr(line, ')') : nullptr;
        ok = after && std::sscanf(after + 2, "%*c %*d %*d %*d %*d %*d %*u %*u %*u %*u %*u %*u %*u %*d %*d %*d %*d %*d %*d %llu",
                                  &start_ticks) == 1;
    }
    if (stat) std::fclose(stat);
    if (uptime) std::fclose(uptime);
    if (!ok) return -1;
    return up * 1000.0 - static_cast<double>(start_ticks) * 1000.0 / static_cast<double>(sysconf(_SC_CLK_TCK));
}

}  // namespace

// Resident memory now, in MB (VmRSS).
double rss_mb() {
    std::FILE* status = std::fopen("/proc/self/status", "r");
    if (!status) return -1;
    char line[256];
    double kb = -1;
    while (std::fgets(line, sizeof line, status))
        if (std::strncmp(line, "VmRSS:", 6) == 0) kb = std::atof(line + 6);
    std::fclose(status);
    return kb / 1024.0;
}

// Spins the event loop until `done` or `timeout_ms`; false on the timeout.
template <typename Done>
bool wait_until(Done done, double timeout_ms = 120000) {
    const auto start = Clock::now();
    while (!done()) {
        if (ms_since(start) > timeout_ms) return false;
        QApplication::processEvents(QEventLoop::AllEvents, 5);
    }
    return true;
}

// (e) The manifest tree on a file of many names (bench/make_workload --names 1000000 --visible
// 300): a window from nothing to interactive with the tree and the frame's figures in; search
// keystrokes to the updated tree; expanding the node with the most children; the figures
// against decoding the ranks; the tree's memory. Targets: <= 2 s, <= 50 ms, <= 50 ms, <= 1.2x,
// <= 300 MB.
int bench_tree(const std::filesystem::path& file, int runs) {
    MainWindow::Options options;
    options.ocio_configs = {CRYPTOMATTE_VIEWER_SOURCE_OCIO};
    options.use_settings = false;
    const QString path = QString::fromStdString(file.string());
    fmt::print("tree benchmark on {} ({:.1f} MB)\n", file.string(),
               static_cast<double>(std::filesystem::file_size(file)) / 1e6);

    std::vector<double> interactive;
    std::unique_ptr<MainWindow> window;
    double rss_before = 0, rss_loaded = 0;
    for (int r = 0; r < runs; ++r) {
        window.reset();
        QApplication::processEvents();
        rss_before = rss_mb();
        const auto start = Clock::now();
        window = std::make_unique<MainWindow>(options);
        window->resize(1600, 1000);
        window->show();
        bool finished = false;
        double finished_ms = 0, tree_ms = 0;
        QObject::connect(window.get(), &MainWindow::load_finished, [&] {
            finished = true;
            finished_ms = ms_since(start);
        });
        QObject::connect(window.get(), &MainWindow::outline_updated, [&] {
            if (tree_ms == 0 && window->manifest_panel()->tree()->outline()) tree_ms = ms_since(start);
        });
        window->open(path);
        if (!wait_until([&] { return finished && !window->outline_pending(); })) {
            fmt::print(stderr, "bench_viewer: the tree did not come in 120 s\n");
            return 1;
        }
        QApplication::processEvents();  // the panel painted
        interactive.push_back(ms_since(start));
        rss_loaded = rss_mb();
        fmt::print("  run {}: window to interactive with the tree and figures: {:.0f} ms (tree shown at {:.0f} ms, "
                   "whole frame loaded at {:.0f} ms)\n",
                   r + 1, interactive.back(), tree_ms, finished_ms);
    }
    ManifestPanel* panel = window->manifest_panel();
    ManifestTreeModel* tree = panel->tree();
    const ManifestOutline* outline = tree->outline();
    const std::size_t nodes = outline->tree().nodes().size();
    const double tree_mb = static_cast<double>(outline->memory_bytes()) / 1e6;
    const double figures_mb =
        static_cast<double>(tree->figures()->nodes.entries().capacity() * sizeof(std::pair<TreeIndex, IdFigures>)) /
        1e6;

    // Search: typing a name one key at a time, each keystroke to the tree laid out and painted.
    panel->set_visible_only(false);
    QApplication::processEvents();
    const std::string typed = "instances:12345";
    double worst_key = 0, total_key = 0;
    std::size_t last_matches = 0;
    for (std::size_t n = 1; n <= typed.size(); ++n) {
        const auto t = Clock::now();
        panel->set_filter(QString::fromStdString(typed.substr(0, n)));
        panel->view()->viewport()->repaint();
        const double ms = ms_since(t);
        worst_key = std::max(worst_key, ms);
        total_key += ms;
        last_matches = tree->search_matches();
    }
    const auto t_clear = Clock::now();
    panel->set_filter(QString());
    panel->view()->viewport()->repaint();
    const double clear_ms = ms_since(t_clear);

    // Expanding the node with the most children (the view makes rows for the visible ones only).
    TreeIndex widest = 0;
    for (TreeIndex i = 1; i < nodes; ++i)
        if (outline->tree().nodes()[i].child_count > outline->tree().nodes()[widest].child_count) widest = i;
    const TreeNode& wide = outline->tree().nodes()[widest];
    for (QModelIndex up = tree->index_of(wide.parent); up.isValid(); up = up.parent()) panel->view()->expand(up);
    QApplication::processEvents();
    const auto t_expand = Clock::now();
    panel->view()->expand(tree->index_of(widest));
    panel->view()->scrollTo(tree->index_of(widest), QAbstractItemView::PositionAtTop);
    panel->view()->viewport()->repaint();
    const double expand_ms = ms_since(t_expand);
    // Proof that the rows are laid out: the scroll range spans them.
    const int scroll_rows = panel->view()->verticalScrollBar()->maximum();
    if (!panel->view()->isExpanded(tree->index_of(widest)) || scroll_rows < static_cast<int>(wide.child_count) / 2) {
        fmt::print(stderr, "bench_viewer: {} did not expand ({} rows of scroll)\n", std::string(wide.path), scroll_rows);
        return 1;
    }

    // The figures against decoding the ranks, in this process, same thread count (2 cores).
    const CryptomatteFile opened = CryptomatteFile::open(file);
    const CryptomatteType& type = opened.type(window->model().type());
    std::vector<double> decode, figures;
    auto shared_outline = tree->figures()->outline;
    for (int r = 0; r < 3; ++r) {
        auto t = Clock::now();
        const RankImage ranks = read_ranks(opened, type);
        decode.push_back(ms_since(t));
        t = Clock::now();
        const OutlineFigures f = outline_figures(shared_outline, ranks);
        figures.push_back(ms_since(t));
    }
    const double decode_ms = *std::min_element(decode.begin(), decode.end());
    const double figures_ms = *std::min_element(figures.begin(), figures.end());

    // Where the outline's time goes, in this process on the manifest loaded.
    const auto t_tree = Clock::now();
    const std::size_t built = ManifestTree(*outline->manifest()).nodes().size();
    const double tree_build_ms = ms_since(t_tree);
    const auto t_collisions = Clock::now();
    const std::size_t collisions = outline->manifest()->collisions().size();
    const double collisions_ms = ms_since(t_collisions);
    const auto t_outline = Clock::now();
    const ManifestOutline again(outline->manifest(), "/:");
    const double outline_ms = ms_since(t_outline);
    fmt::print("names {}, tree nodes {}, visible names {}; the outline {:.0f} ms: the tree {:.0f} ms ({} nodes), "
               "collisions {:.0f} ms ({})\n",
               outline->manifest()->size(), nodes, tree->figures()->visible_names, outline_ms, tree_build_ms, built,
               collisions_ms, collisions);
    fmt::print("| measure | measured | goal |\n|---|---|---|\n");
    // The first run is the start a user sees: later windows of the process reuse memory the
    // first one faulted in, so they are faster than any fresh start.
    fmt::print("| window to interactive, tree and figures in (the first run, a fresh process; best of {}: {:.0f} ms) "
               "| {:.0f} ms | <= 2000 ms |\n",
               runs, *std::min_element(interactive.begin(), interactive.end()), interactive.front());
    fmt::print("| search keystroke to the tree painted (worst of {} keys typing \"{}\"; {} found at the end) "
               "| {:.1f} ms (mean {:.1f}; clearing {:.1f}) | <= 50 ms |\n",
               typed.size(), typed, last_matches, worst_key, total_key / typed.size(), clear_ms);
    fmt::print("| expanding {} ({} children) to painted | {:.1f} ms (the view scrolls over {} rows) | <= 50 ms |\n",
               std::string(wide.path), wide.child_count, expand_ms, scroll_rows);
    fmt::print("| figures for every name (coverage_stats + subtree sums) vs decoding the ranks | {:.0f} ms vs {:.0f} ms: "
               "{:.2f}x alone, {:.2f}x with the decode | <= 1.2x |\n",
               figures_ms, decode_ms, figures_ms / decode_ms, (decode_ms + figures_ms) / decode_ms);
    fmt::print("| tree memory: tree and search text {:.0f} MB + figures {:.0f} MB | {:.0f} MB (process RSS {:.0f} -> "
               "{:.0f} MB with the file loaded) | <= 300 MB |\n",
               tree_mb, figures_mb, tree_mb + figures_mb, rss_before, rss_loaded);
    return 0;
}

int main(int argc, char** argv) {
    keep_freed_memory();  // as the viewer does
    if (!std::getenv("QT_QPA_PLATFORM")) setenv("QT_QPA_PLATFORM", "offscreen", 1);
    std::filesystem::path file =
        std::filesystem::temp_directory_path() / "cryptomatte_bench_4k.exr";
    bool regenerate = false;
    int runs = 3, picks = 2000;
    std::filesystem::path tree_file;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--file" && i + 1 < argc)
            file = argv[++i];
        else if (a == "--regenerate")
            regenerate = true;
        else if (a == "--runs" && i + 1 < argc)
            runs = std::max(1, std::atoi(argv[++i]));
        else if (a == "--picks" && i + 1 < argc)
            picks = std::max(1, std::atoi(argv[++i]));
        else if (a == "--tree" && i + 1 < argc)
            tree_file = argv[++i];
        else {
            fmt::print(stderr,
                       "usage: bench_viewer [--file PATH] [--regenerate] [--runs N] [--picks N] [--tree FILE]\n");
            return 2;
        }
    }
    QApplication app(argc, argv);
    if (!tree_file.empty()) {
        try {
            return bench_tree(tree_file, runs);
        } catch (const Error& e) {
            fmt::print(stderr, "bench_viewer: error: {}\n", e.what());
            return 1;
        }
    }
    try {
        if (regenerate || !std::filesystem::exists(file)) {
            const auto t = Clock::now();
            write_bench_file(file);
            fmt::print("wrote {} ({}x{}, {} ranks, {} IDs, ZIP, {:.1f} MB) in {:.0f} ms\n",
                       file.string(), kWidth, kHeight, kRanks, kCellsX * kCellsY,
                       static_cast<double>(std::filesystem::file_size(file)) / 1e6, ms_since(t));
        } else {
            fmt::print("using {} ({:.1f} MB)\n", file.string(),
                       static_cast<double>(std::filesystem::file_size(file)) / 1e6);
        }
    } catch (const Error& e) {
        fmt::print(stderr, "bench_viewer: error: {}\n", e.what());
        return 1;
    }

    MainWindow::Options options;
    options.ocio_configs = {CRYPTOMATTE_VIEWER_SOURCE_OCIO};
    options.use_settings = false;
    MainWindow window(options);
    window.resize(1600, 1000);
    // (d) asks for the requested mode drawn once the ranks are in: Matte needs nothing else.
    window.set_mode(ViewMode::Matte);
    window.matte_list_field()->setText(QStringLiteral("/set/object_0?0"));
    window.apply_matte_list();
    window.show();
    QApplication::processEvents();
    // Process start to a shown window: what a whole-process load adds to time_open's times.
    const double startup_ms = ms_since_process_start();

    // (b) Opening to the first image, a few times: the first run also warms the page cache.
    const QString path = QString::fromStdString(file.string());
    std::vector<OpenTimes> opens;
    for (int r = 0; r < runs; ++r) {
        opens.push_back(time_open(window, path));
        const OpenTimes& t = opens.back();
        fmt::print(
            "open run {}: first band {:.0f} ms, whole frame (coarse) {:.0f} ms ({:.0f} ms CPU), "
            "all ranks {:.0f} ms, beauty and every type {:.0f} ms\n",
            r + 1, t.first, t.coarse, t.coarse_cpu, t.ranks, t.complete);
        if (window.model().state() != ImageModel::State::Ready) {
            fmt::print(stderr, "bench_viewer: error: {}\n", window.model().error());
            return 1;
        }
    }
    auto column = [&](double OpenTimes::*field) {
        std::vector<double> v;
        for (const OpenTimes& t : opens) v.push_back(t.*field);
        return stats(v);
    };

    // (a) Picking: the hover readout and Keyer::pick at random pixels of the loaded frame,
    // through the model the window uses. Add then Remove keeps the list one entry long.
    ImageModel& model = const_cast<ImageModel&>(window.model());
    std::mt19937 random(7);
    std::uniform_int_distribution<int> xs(0, kWidth - 1), ys(0, kHeight - 1);
    std::vector<double> readout_ms, pick_ms, both_ms;
    std::size_t text = 0;
    for (int i = 0; i < picks; ++i) {
        const int x = xs(random), y = ys(random);
        const auto t0 = Clock::now();
        text += model.readout(x, y).text().size();
        const double t_readout = ms_since(t0);
        const auto t1 = Clock::now();
        const auto action = i % 2 ? Keyer::PickAction::Remove : Keyer::PickAction::Add;
        model.pick(x, y, action);
        if (action == Keyer::PickAction::Add) model.pick(x, y, Keyer::PickAction::Remove);
        const double t_pick = ms_since(t1);
        readout_ms.push_back(t_readout);
        pick_ms.push_back(t_pick);
        both_ms.push_back(t_readout + t_pick);
    }

    // For context, not a target: a click in the window, which also redraws the Highlight
    // view (a 4K matte and tint) and the manifest check marks.
    window.set_mode(ViewMode::Highlight);
    std::vector<double> click_ms;
    for (int i = 0; i < 10; ++i) {
        const auto t = Clock::now();
        emit window.canvas()->picked(xs(random), ys(random), {});
        click_ms.push_back(ms_since(t));
    }

    // (c) Playback: a 1080p sequence whose objects move one cell per frame, every frame decoded
    // ahead into the cache first; then frames shown as fast as they can be (the timer at its
    // fastest), in the matte and highlight modes, over a selection of a tenth of the names.
    const std::filesystem::path sequence = std::filesystem::temp_directory_path() / "cryptomatte_bench_play";
    std::filesystem::create_directories(sequence);
    for (int f = 1; f <= kPlayFrames; ++f) {
        const std::filesystem::path frame = sequence / fmt::format("play.{:04d}.exr", f);
        if (regenerate || !std::filesystem::exists(frame)) write_bench_file(frame, kPlayWidth, kPlayHeight, f);
    }
    MainWindow player(options);
    player.resize(1600, 1000);
    player.show();
    QApplication::processEvents();
    {
        QEventLoop wait;
        const auto done = QObject::connect(&player, &MainWindow::load_finished, &wait, &QEventLoop::quit);
        player.open(QString::fromStdString((sequence / "play.####.exr").string()));
        QTimer::singleShot(120000, &wait, &QEventLoop::quit);
        wait.exec();
        QObject::disconnect(done);
    }
    const auto cache_start = Clock::now();
    const auto all_cached = [&] {
        const std::vector<bool> cached = player.frame_cache().cached();
        return std::count(cached.begin(), cached.end(), true) == kPlayFrames;
    };
    while (!all_cached() && ms_since(cache_start) < 120000) QApplication::processEvents(QEventLoop::AllEvents, 50);
    const double cache_ms = ms_since(cache_start);
    player.matte_list_field()->setText(QStringLiteral("/set/object_0?0"));
    player.apply_matte_list();
    player.set_fps(120);  // as fast as frames can be shown: the timer never waits on them
    // Frames per second over `loops` passes of the range, each frame painted once when shown.
    // The first pass of a mode converts each frame's beauty (Highlight); later passes reuse it.
    auto play_fps = [&](ViewMode mode, int loops) {
        player.set_mode(mode);
        QApplication::processEvents();
        const int frames = loops * kPlayFrames;
        const auto start = Clock::now();
        player.set_playing(true);
        int painted = player.frame_index();
        while (player.frames_played() < frames && ms_since(start) < 60000) {
            QApplication::processEvents(QEventLoop::AllEvents, 2);
            if (player.frame_index() != painted) {
                painted = player.frame_index();
                player.canvas()->repaint();  // as the screen would show it
            }
        }
        const double seconds = ms_since(start) / 1000.0;
        const int played = player.frames_played();
        player.set_playing(false);
        return played / seconds;
    };
    const double matte_first = play_fps(ViewMode::Matte, 1);
    const double matte_fps = play_fps(ViewMode::Matte, 3);
    const double highlight_first = play_fps(ViewMode::Highlight, 1);
    const double highlight_fps = play_fps(ViewMode::Highlight, 3);

    const Stats first = column(&OpenTimes::first), coarse = column(&OpenTimes::coarse);
    const Stats coarse_cpu = column(&OpenTimes::coarse_cpu);
    const Stats ranks = column(&OpenTimes::ranks), complete = column(&OpenTimes::complete);
    const Stats pick = stats(both_ms), readout = stats(readout_ms), keyer = stats(pick_ms);
    const Stats click = stats(click_ms);
    fmt::print(
        "\nresults ({} hardware threads, load average {}, {} runs, {} picks, readout text {} "
        "bytes)\n",
        std::thread::hardware_concurrency(), load_average(), runs, picks, text);
    fmt::print(
        "(a) picking at 4K, readout + Keyer::pick: mean {:.3f} ms, p95 {:.3f} ms, max {:.3f} ms "
        "(target <= 5 ms) {}\n",
        pick.mean, pick.p95, pick.max, pick.p95 <= 5.0 ? "OK" : "MISSED");
    fmt::print("    readout alone: mean {:.3f} ms; Keyer::pick alone: mean {:.3f} ms\n",
               readout.mean, keyer.mean);
    fmt::print("    click in the window incl. Highlight redraw: median {:.0f} ms\n", click.p50);
    fmt::print(
        "(b) open to first image (whole frame, coarse): median {:.0f} ms, worst {:.0f} ms "
        "(target <= 1000 ms) {}\n",
        coarse.p50, coarse.max, coarse.p50 <= 1000.0 ? "OK" : "MISSED");
    fmt::print("    CPU spent until then (all threads): median {:.0f} ms; load average now {}\n",
               coarse_cpu.p50, load_average());
    fmt::print(
        "    first band painted: median {:.0f} ms; every rank in memory: median {:.0f} ms; "
        "beauty and every type: median {:.0f} ms\n",
        first.p50, ranks.p50, complete.p50);
    // (d) Against the floor, measured now: the 4K file's rank channels through OpenEXR.
    const double floor_s = command_seconds(fmt::format("'{}' '{}' CryptoObject --threads 2 --runs 3 2>/dev/null",
                                                       CRYPTOMATTE_DECODE_FLOOR, file.string()));
    const double screenshot_s = wall_seconds(
        fmt::format("QT_QPA_PLATFORM=offscreen '{}' '{}' --mode matte --select '/set/object_0?0' --screenshot '{}' "
                    ">/dev/null 2>&1",
                    CRYPTOMATTE_VIEWER_EXE, file.string(), (std::filesystem::temp_directory_path() / "bench_shot.png").string()),
        runs);
    const auto ratio = [&](double seconds) { return floor_s > 0 ? seconds / floor_s : -1.0; };
    fmt::print(
        "(c) playback at {}x{}, {} frames cached ({:.0f} MB, decoded ahead in {:.0f} ms), looping: matte {:.1f} fps, "
        "highlight {:.1f} fps (target >= 24) {}\n",
        kPlayWidth, kPlayHeight, kPlayFrames, static_cast<double>(player.frame_cache().bytes()) / 1e6, cache_ms,
        matte_fps, highlight_fps, std::min(matte_fps, highlight_fps) >= 24.0 ? "OK" : "MISSED");
    fmt::print("    the first pass of each mode: matte {:.1f} fps, highlight {:.1f} fps (each frame's beauty converted)\n",
               matte_first, highlight_first);
    // The interactive load as a whole process: start to a shown window, then open to every
    // rank in memory with the matte drawn (the median of the runs).
    const double interactive_s = (std::max(0.0, startup_ms) + ranks.p50) / 1000.0;
    fmt::print(
        "(d) 4K against the floor (OpenEXR decoding the type's ranks, 2 threads: {:.2f} s), whole process: start "
        "({:.0f} ms to the window) to every rank in memory and the matte drawn {:.2f} s = {:.2f}x, --screenshot "
        "to the written PNG {:.2f} s = {:.2f}x (targets <= 0.5x) {}\n",
        floor_s, startup_ms, interactive_s, ratio(interactive_s), screenshot_s, ratio(screenshot_s),
        ratio(interactive_s) <= 0.5 && ratio(screenshot_s) <= 0.5 ? "OK" : "MISSED");
    return 0;
}
