// The Qt-free model on the bundled cornellBox sample: loading (in one go, band by band,
// superseded, broken), the readout, Nuke-rule picking through the Keyer, the matte list,
// tree nodes checked (select_subtree), mattes and their sums, sequences, export and colour management.
// moc reads this file: no raw string literals here (Qt 6.4 moc misparses them).
#include "fixtures.h"

#include "model/display_renderer.h"
#include <cryptomatte/display_transform.h>
#include "model/image_source.h"

#include <cryptomatte/error.h>
#include <cryptomatte/file.h>
#include <cryptomatte/image_io.h>

#include <QTemporaryDir>
#include <QTest>

#include <algorithm>
#include <cstdlib>
#include <fstream>

using namespace cryptomatte;
using namespace cryptomatte::viewer;
using namespace cryptomatte::viewer::test;
using Kind = LoadUpdate::Kind;

namespace {

std::string asterisk_hex() { return id_to_hex(id_from_name("has_*_asterisk")); }

}  // namespace

class TestViewerModel : public QObject {
    Q_OBJECT

private:
    ModelLoader loader_;
    ImageModel model_;

    void load_cornell(ImageModel& model,
                      LoadRequest::Progressive progressive = LoadRequest::Progressive::Never) {
        LoadRequest request{kCornell, {}, progressive};
        const auto kinds = loader_.load(model, request);
        QVERIFY(!kinds.empty());
        QCOMPARE(kinds.back(), Kind::Complete);
    }

private slots:
    void initTestCase() {
        load_cornell(model_);
        QCOMPARE(model_.state(), ImageModel::State::Ready);
    }

    void loads_the_sample() {
        QCOMPARE(model_.type(), std::string("uCryptoWildcard"));
        QCOMPARE(model_.type_names(), std::vector<std::string>{"uCryptoWildcard"});
        QCOMPARE(model_.display_window(), (Box{0, 0, 959, 539}));
        QCOMPARE(model_.data_window(), (Box{167, 0, 792, 539}));
        QVERIFY(model_.loaded_type() != nullptr);
        QCOMPARE(model_.loaded_type()->ranks->rank_count(), std::size_t{6});
        QCOMPARE(model_.loaded_type()->manifest->size(), std::size_t{7});
        QVERIFY(model_.has_beauty());
    }

    void readout_lists_every_rank() {
        const PixelReadout r = model_.readout(kAsteriskX, kPickY);
        QVERIFY(r.inside_display && r.inside_data && r.decoded);
        QCOMPARE(r.ranks.size(), std::size_t{6});
        const auto it = std::find_if(r.ranks.begin(), r.ranks.end(), [](const RankSample& k) {
            return k.names == std::vector<std::string>{"has_*_asterisk"};
        });
        QVERIFY(it != r.ranks.end());
        QCOMPARE(it->coverage, 1.0f);
        const std::string text = r.text();
        QVERIFY2(text.find("pixel (600, 389)") == 0, text.c_str());
        const std::string line =
            "rank " + std::to_string(it->rank) + "  " + asterisk_hex() + "  1.0000  has_*_asterisk";
        QVERIFY2(text.find(line) != std::string::npos, text.c_str());
        QVERIFY2(text.find("matte 0.0000") != std::string::npos, text.c_str());
        QVERIFY2(text.find("R 0.0000  G 0.0000  B 0.0000  A 1.0000") != std::string::npos,
                 text.c_str());

        const PixelReadout sphere = model_.readout(kSphereX, kPickY);
        QVERIFY(sphere.text().find("sphere_?_2") != std::string::npos);
        // Left of the data window (x < 167) there are no ranks.
        const PixelReadout outside = model_.readout(100, kPickY);
        QVERIFY(outside.inside_display && !outside.inside_data);
        QVERIFY(outside.text().find("outside the data window") != std::string::npos);
        QCOMPARE(model_.readout(-1, 0).inside_display, false);
    }

    void picks_follow_the_nuke_rule() {
        ImageModel& m = model_;
        QVERIFY(!m.set_matte_list(""));
        auto entry = m.pick(kAsteriskX, kPickY, Keyer::PickAction::Add);
        QVERIFY(entry);
        QCOMPARE(entry->text, std::string("has_*_asterisk"));
        QCOMPARE(m.matte_list(), std::string(kAsteriskList));
        QCOMPARE(m.selection().size(), std::size_t{1});
        QVERIFY(std::abs(m.matte().sum() - kAsteriskSum) < kSumTolerance);
        QCOMPARE(*m.readout(kAsteriskX, kPickY).matte, 1.0f);

        // The asterisk is selected and is the only rank there: nothing more to add.
        QVERIFY(!m.pick(kAsteriskX, kPickY, Keyer::PickAction::Add));

        QVERIFY(m.pick(kSphereX, kPickY, Keyer::PickAction::Add));
        QCOMPARE(m.matte_list(), std::string(kBothList));
        QVERIFY(std::abs(m.matte().sum() - (kAsteriskSum + kSphereSum)) < kSumTolerance);

        QVERIFY(m.pick(kAsteriskX, kPickY, Keyer::PickAction::Remove));
        QCOMPARE(m.matte_list(), std::string(kSphereList));
        QVERIFY(std::abs(m.matte().sum() - kSphereSum) < kSumTolerance);
        QCOMPARE(m.matte_list_for_clipboard(), std::string(kSphereList));

        // A name and its <ID> are one entry: Ctrl+click drops the ID spelling, and a click
        // lifts an exclusion instead of writing the name a second time.
        QVERIFY(!m.set_matte_list(format_float_id(id_from_name("has_*_asterisk"))));
        QVERIFY(m.pick(kAsteriskX, kPickY, Keyer::PickAction::Remove));
        QCOMPARE(m.matte_list(), std::string());
        QVERIFY(!m.set_matte_list(std::string(kAsteriskList) + ", -" + format_float_id(id_from_name("has_*_asterisk"))));
        QVERIFY(m.pick(kAsteriskX, kPickY, Keyer::PickAction::Add));
        QCOMPARE(m.matte_list(), std::string(kAsteriskList));

        // Outside the data window nothing is picked.
        QVERIFY(!m.pick(10, 10, Keyer::PickAction::Add));
    }

    void matte_list_uses_the_cli_grammar() {
        ImageModel& m = model_;
        QVERIFY(!m.set_matte_list(kSphereList));
        const auto error = m.set_matte_list("\"unclosed");
        QVERIFY(error);
        QVERIFY2(error->find("matte list:") != std::string::npos, error->c_str());
        QCOMPARE(m.matte_list(), std::string(kSphereList));  // kept

        // Wildcards stay unexpanded in the list and resolve against the manifest.
        QVERIFY(!m.set_matte_list("\"has_\\*_asterisk\", sphere_*"));
        QCOMPARE(m.selection().size(), std::size_t{2});
        QVERIFY(std::abs(m.matte().sum() - (kAsteriskSum + kSphereSum)) < kSumTolerance);

        QVERIFY(!m.set_matte_list("*Rect*"));
        QCOMPARE(m.selection().size(), std::size_t{2});
        QVERIFY(!m.set_matte_list("*Rect*, -Rect_]_left"));
        QCOMPARE(m.selection().size(), std::size_t{1});
        QVERIFY(m.is_selected(id_from_name("Rect_[]_right")));

        // A raw <float> ID selects by its bits.
        const std::string raw = format_float_id(id_from_name("sphere_?_2"));
        QVERIFY(!m.set_matte_list(raw));
        QVERIFY(std::abs(m.matte().sum() - kSphereSum) < kSumTolerance);

        // A pattern that matches nothing is reported, not an error.
        QVERIFY(!m.set_matte_list("nothing_*"));
        QVERIFY(m.selection().empty());
        QVERIFY(!m.selection_warnings().empty());
    }

    void tree_nodes_checked_edit_the_list() {
        ImageModel& m = model_;
        QVERIFY(!m.set_matte_list(""));
        const ManifestTree tree(*m.loaded_type()->manifest);
        const TreeIndex rect = *tree.find("Rect_]_left");
        QVERIFY(!m.select_node(tree, rect, true));
        QCOMPARE(m.matte_list(), std::string("\"Rect_\\]_left\""));
        QVERIFY(!m.select_node(tree, rect, false));
        QCOMPARE(m.matte_list(), std::string());
        // Unchecking a name selected through a pattern excludes it.
        QVERIFY(!m.set_matte_list("*Rect*"));
        QVERIFY(!m.select_node(tree, rect, false));
        QCOMPARE(QString::fromStdString(m.matte_list()), QString("*Rect*, -\"Rect_\\]_left\""));
        QCOMPARE(m.selection().size(), std::size_t{1});
        QVERIFY(!m.is_selected(id_from_name("Rect_]_left")));
        QVERIFY(!m.select_node(tree, rect, true));
        QCOMPARE(m.matte_list(), std::string("*Rect*"));
        QCOMPARE(m.selection().size(), std::size_t{2});
        // An exclusion outside the node that would undo the add: core's error, the list kept.
        QVERIFY(!m.set_matte_list("*, -Rect*"));
        QCOMPARE(m.select_node(tree, rect, true).value_or(""),
                 std::string("cannot add Rect_]_left: the exclusion -Rect* still removes part of it; remove that "
                             "exclusion first"));
        QCOMPARE(m.matte_list(), std::string("*, -Rect*"));
    }

    void exports_the_matte() {
        QTemporaryDir dir;
        QVERIFY(!model_.set_matte_list(kAsteriskList));
        const std::filesystem::path exr = dir.filePath("matte.exr").toStdString();
        model_.export_matte(exr);
        const FloatImage back = read_image(exr);
        QCOMPARE(back.channels, std::vector<std::string>{"A"});
        QVERIFY(std::abs(back.sum() - kAsteriskSum) < kSumTolerance);
        const std::filesystem::path png = dir.filePath("matte.png").toStdString();
        model_.export_matte(png);
        QVERIFY(std::filesystem::file_size(png) > 0);
        // Never over the input.
        QVERIFY_THROWS_EXCEPTION(Error, model_.export_matte(kCornell));
    }

    void progressive_load_matches_the_one_shot() {
        ImageModel m;
        LoadRequest request{kCornell, {}, LoadRequest::Progressive::Always};
        DisplayTransform transform = DisplayTransform::from_config(kShippedConfig);
        DisplayRenderer renderer;
        std::shared_ptr<const DisplayImage> progressive;
        int updates = 0;
        bool coarse_seen = false;
        m.expect(loader_.loader().load(request));
        std::vector<Kind> kinds;
        std::shared_ptr<const RankImage> banded;  // the ranks the bands were joined into
        for (;;) {
            const auto kind = loader_.next(m, std::chrono::seconds(120));
            QVERIFY(kind);
            kinds.push_back(*kind);
            if (*kind == Kind::Ranks && m.loaded_type()) banded = m.loaded_type()->ranks;
            if (m.frame() == nullptr && !m.bands().empty()) {
                progressive = renderer.render(m, ViewMode::Beauty, transform);
                updates = static_cast<int>(m.bands().size());
                QCOMPARE(renderer.effective_mode(), ViewMode::Colors);
                if (m.coarse() && !coarse_seen) {
                    coarse_seen = true;
                    // Bands 0 and 16 of the 17 (540 rows in 32s), spread over the frame.
                    QCOMPARE(updates, 2);
                    QVERIFY(!progressive->complete());
                    QCOMPARE(progressive->valid_ranges(),
                             (std::vector<std::pair<int, int>>{{0, 31}, {512, 539}}));
                }
            }
            if (kinds.back() == Kind::Complete || kinds.back() == Kind::Failed) break;
        }
        QVERIFY(coarse_seen);
        QCOMPARE(kinds.front(), Kind::Opened);
        QCOMPARE(kinds.back(), Kind::Complete);
        QCOMPARE(updates, 5);  // then band 8, then bands 1-7 and 9-15 in one read each
        QCOMPARE(band_runs(17),
                 (std::vector<std::pair<int, int>>{{0, 0}, {16, 16}, {8, 8}, {1, 7}, {9, 15}}));
        QCOMPARE(band_runs(68).size(), std::size_t{5 + 4 + 9});
        QCOMPARE(coarse_runs(68), 5);
        QCOMPARE(band_runs(8), (std::vector<std::pair<int, int>>{{0, 0}, {1, 7}}));
        QCOMPARE(band_runs(1), (std::vector<std::pair<int, int>>{{0, 0}}));
        QVERIFY(std::find(kinds.begin(), kinds.end(), Kind::Ranks) != kinds.end());
        QVERIFY(progressive && progressive->complete());
        // The whole frame shares the ranks the bands made: they are decoded once (issue 16).
        QVERIFY(banded && m.loaded_type()->ranks == banded);

        // Every band pasted gives exactly the palette of the whole ranks.
        const DisplayImage whole = to_display(m.preview(PreviewMode::Colors), transform);
        QCOMPARE(progressive->pixels.size(), whole.pixels.size());
        QVERIFY(progressive->pixels == whole.pixels);
        QVERIFY(!m.set_matte_list(model_.matte_list()));
        QCOMPARE(m.readout(kAsteriskX, kPickY).text(), model_.readout(kAsteriskX, kPickY).text());
    }

    void a_new_load_redraws_its_bands() {
        // Two progressive loads of the same size: the second's first band must be drawn,
        // not taken for the first's.
        auto file = std::make_shared<const CryptomatteFile>(CryptomatteFile::open(kCornell));
        const DisplayTransform transform = DisplayTransform::from_config(kShippedConfig);
        DisplayRenderer renderer;
        ImageModel m;
        for (std::uint64_t request : {1u, 2u}) {
            m.expect(request);
            LoadUpdate opened;
            opened.kind = Kind::Opened;
            opened.request = request;
            opened.file = file;
            opened.type = "uCryptoWildcard";
            opened.bands_total = 17;
            QVERIFY(m.apply(opened));
            LoadUpdate band = opened;
            band.kind = Kind::Band;
            band.rows = Box{0, 0, 959, 31};
            band.preview = FloatImage(band.rows, Box{0, 0, 959, 539}, {"R", "G", "B"});
            std::fill(band.preview.pixels.begin(), band.preview.pixels.end(),
                      request == 1 ? 0.0f : 1.0f);
            band.bands_done = 1;
            QVERIFY(m.apply(band));
            const auto image = renderer.render(m, ViewMode::Colors, transform);
            QCOMPARE(image->at(kAsteriskX, 10), request == 1 ? 0xff000000u : 0xffffffffu);
            QCOMPARE(image->valid_ranges(), (std::vector<std::pair<int, int>>{{0, 31}}));
        }
    }

    void stale_loads_never_replace_newer_ones() {
        std::mutex mutex;
        std::vector<std::uint64_t> published;
        std::vector<LoadUpdate> updates;
        std::uint64_t first = 0, second = 0;
        {
            FrameLoader loader([&](LoadUpdate u) {
                std::lock_guard lock(mutex);
                published.push_back(u.request);
                updates.push_back(std::move(u));
            });
            first = loader.load({kCornell, {}, LoadRequest::Progressive::Always});
            second = loader.load({kMultichannel, {}, LoadRequest::Progressive::Never});
            QTRY_VERIFY_WITH_TIMEOUT(!loader.busy(), 60000);
        }
        QVERIFY(second > first);
        // Request order: once the second publishes, the first never does again.
        QVERIFY(std::is_sorted(published.begin(), published.end()));
        QVERIFY(!published.empty());
        QCOMPARE(published.back(), second);
        ImageModel m;
        m.expect(second);
        for (const LoadUpdate& u : updates) m.apply(u);
        QCOMPARE(m.path(), kMultichannel);
        QCOMPARE(m.state(), ImageModel::State::Ready);
        // The model ignores an update of another request even if it arrives late.
        LoadUpdate stale;
        stale.kind = Kind::Failed;
        stale.request = first;
        stale.error = "stale";
        QVERIFY(!m.apply(stale));
        QCOMPARE(m.state(), ImageModel::State::Ready);
    }

    void broken_files_fail_with_the_core_error() {
        const std::filesystem::path readme =
            std::filesystem::path(CRYPTOMATTE_SOURCE_DIR) / "README.md";
        std::string expected;
        try {
            CryptomatteFile::open(readme);
        } catch (const Error& e) {
            expected = e.what();
        }
        QVERIFY(!expected.empty());
        ImageModel m;
        const auto kinds = loader_.load(m, {readme, {}, LoadRequest::Progressive::Auto});
        QCOMPARE(kinds.back(), Kind::Failed);
        QCOMPARE(m.state(), ImageModel::State::Failed);
        QCOMPARE(m.error(), expected);
        QCOMPARE(m.error(), readme.string() + ": not an OpenEXR file");
        QVERIFY(m.frame() == nullptr);
        QVERIFY(!m.pick(1, 1, Keyer::PickAction::Add));
        QVERIFY(!m.readout(1, 1).inside_display);

        QTemporaryDir dir;
        const std::filesystem::path truncated = dir.filePath("truncated.exr").toStdString();
        {
            std::ifstream in(kCornell, std::ios::binary);
            std::vector<char> head(4096);
            in.read(head.data(), static_cast<std::streamsize>(head.size()));
            std::ofstream(truncated, std::ios::binary)
                .write(head.data(), static_cast<std::streamsize>(head.size()));
        }
        const auto more = loader_.load(m, {truncated, {}, LoadRequest::Progressive::Auto});
        QCOMPARE(more.back(), Kind::Failed);
        QVERIFY2(m.error().find(truncated.string()) == 0, m.error().c_str());
    }

    void several_types() {
        ImageModel m;
        QCOMPARE(loader_.load(m, {kMultichannel, "crypto_material", {}}).back(), Kind::Complete);
        QCOMPARE(m.type_names(),
                 (std::vector<std::string>{"crypto_asset", "crypto_material", "crypto_object"}));
        QCOMPARE(m.type(), std::string("crypto_material"));
        QCOMPARE(m.loaded_type()->manifest->size(), std::size_t{4});
        QVERIFY(m.set_type("crypto_object"));
        QCOMPARE(m.loaded_type()->manifest->size(), std::size_t{407});
        QVERIFY(!m.set_type("no_such_type"));
        QVERIFY(m.loaded_type() == nullptr);
        QVERIFY(m.set_type("crypto_asset"));
    }

    void a_shown_scope_load_reads_only_what_the_view_shows() {
        // --screenshot's load: the chosen type alone, and the image channels only when asked.
        for (const bool image_channels : {false, true}) {
            ImageModel m;
            LoadRequest request{kMultichannel, "crypto_material", LoadRequest::Progressive::Never};
            request.scope = LoadRequest::Scope::Shown;
            request.image_channels = image_channels;
            QCOMPARE(loader_.load(m, request).back(), Kind::Complete);
            QCOMPARE(m.frame()->cryptomattes.size(), std::size_t{1});
            QCOMPARE(m.frame()->cryptomattes.front().name, std::string("crypto_material"));
            QCOMPARE(m.loaded_type()->manifest->size(), std::size_t{4});
            // The chooser still lists every type of the file.
            QCOMPARE(m.type_names().size(), std::size_t{3});
            QCOMPARE(m.frame()->image.channels.empty(), !image_channels);
            QCOMPARE(m.has_beauty(), image_channels);
        }
    }

    void types_that_cannot_be_decoded_are_named_in_the_warnings() {
        // The multichannel sample with its first type's hash misspelt: that type is not offered,
        // and the warnings say why.
        std::ifstream in(kMultichannel, std::ios::binary);
        std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
        const auto at = bytes.find("MurmurHash3_32");
        QVERIFY(at != std::string::npos);
        bytes.replace(at, 14, "MurmurHash9_32");
        QTemporaryDir dir;
        const std::filesystem::path patched = dir.filePath("patched.exr").toStdString();
        std::ofstream(patched, std::ios::binary) << bytes;
        std::string broken;
        const CryptomatteFile file = CryptomatteFile::open(patched);
        for (const CryptomatteType& t : file.types())
            if (!t.usable()) broken = t.name();
        QVERIFY(!broken.empty());

        ImageModel m;
        QCOMPARE(loader_.load(m, {patched, {}, {}}).back(), Kind::Complete);
        QCOMPARE(m.type_names().size(), std::size_t{2});
        const std::string expected = patched.string() + ": " + broken +
                                     ": not shown: unsupported hash 'MurmurHash9_32' (only 'MurmurHash3_32' is defined)";
        const auto warnings = m.warnings();
        QVERIFY2(std::find(warnings.begin(), warnings.end(), expected) != warnings.end(), expected.c_str());
    }

    void a_type_whose_manifest_cannot_be_read_is_shown_without_names() {
        // The sidecar sample without its sidecar: as in the gizmo, the type is offered, its
        // pixels show, picks give <ID>, and the warnings say why.
        QTemporaryDir dir;
        const std::filesystem::path lone = dir.filePath("sidecar_manifest.exr").toStdString();
        std::filesystem::copy_file(kSamples / "sidecar_manifest.exr", lone);
        ImageModel m;
        QCOMPARE(loader_.load(m, {lone, {}, {}}).back(), Kind::Complete);
        QCOMPARE(m.type_names(), std::vector<std::string>{"crypto_asset"});
        QVERIFY(m.loaded_type());
        const auto warnings = m.warnings();
        QVERIFY(std::any_of(warnings.begin(), warnings.end(), [](const std::string& w) {
            return w.find("cannot read sidecar manifest: No such file or directory; going on without names") !=
                   std::string::npos;
        }));
        const auto entry = m.pick(20, 19, Keyer::PickAction::Add);
        QVERIFY(entry);
        QCOMPARE(entry->kind, MatteEntry::Kind::Id);
        QCOMPARE(m.matte_list(), std::string("<100.702384949>"));
        QVERIFY(std::abs(m.matte().sum() - 434.5075) < 1e-3);
    }

    void sequences_resolve_wildcards_per_frame() {
        QTemporaryDir dir;
        const std::filesystem::path folder = dir.path().toStdString();
        write_sequence(folder);
        const std::string pattern = (folder / "shot.####.exr").string();
        const ImageSource source = ImageSource::open(pattern);
        QVERIFY(source.is_sequence());
        QCOMPARE(source.frames.size(), std::size_t{2});
        QCOMPARE(*source.frames[1].frame, 2);
        QCOMPARE(source.label(1), std::string("shot.0002.exr (frame 2 of 1-2)"));
        QCOMPARE(ImageSource::open((folder / "shot.%04d.exr").string()).frames.size(),
                 std::size_t{2});
        // One frame of it opens as the sequence, at that frame.
        const ImageSource from_frame = ImageSource::open((folder / "shot.0002.exr").string());
        QVERIFY(from_frame.is_sequence());
        QCOMPARE(from_frame.initial, std::size_t{1});
        QCOMPARE(from_frame.text, pattern);
        // A file that is not part of a sequence stays one file.
        QVERIFY(!ImageSource::open(kMultichannel.string()).is_sequence());
        QVERIFY_THROWS_EXCEPTION(Error, ImageSource::open((folder / "none.####.exr").string()));

        ImageModel m;
        QVERIFY(!m.set_matte_list("obj_*"));
        QCOMPARE(loader_.load(m, {source.frames[0].path, {}, {}}).back(), Kind::Complete);
        QCOMPARE(m.selection(), IdSet{id_from_name("obj_a1")});
        QCOMPARE(m.matte().sum(), 64.0);
        QCOMPARE(loader_.load(m, {source.frames[1].path, m.type(), {}}).back(), Kind::Complete);
        QCOMPARE(m.matte_list(), std::string("obj_*"));
        QCOMPARE(m.selection(), IdSet{id_from_name("obj_a2")});
        QCOMPARE(m.matte().sum(), 64.0);
    }

    void colour_management() {
        const DisplayTransform ocio = DisplayTransform::from_config(kShippedConfig);
        QVERIFY(ocio.uses_ocio());
        QCOMPARE(ocio.display(), std::string("sRGB"));
        QCOMPARE(ocio.view(), std::string("Standard"));
        QCOMPARE(ocio.views("sRGB"), (std::vector<std::string>{"Standard", "Raw"}));
        const DisplayTransform builtin;
        QVERIFY(!builtin.uses_ocio());
        for (float v : {0.0f, 0.002f, 0.18f, 0.5f, 1.0f}) {
            float a[3] = {v, v, v}, b[3] = {v, v, v};
            ocio.apply(a, 1);
            builtin.apply(b, 1);
            QVERIFY2(std::abs(a[0] - srgb_encode(v)) < 1e-3f, std::to_string(v).c_str());
            QVERIFY(std::abs(b[0] - srgb_encode(v)) < 1e-6f);
        }
        float grey[3] = {0.18f, 0.18f, 0.18f};
        ocio.apply(grey, 1);
        QVERIFY(std::abs(grey[0] - 0.4614f) < 1e-3f);

        // One stop up doubles the linear value before the view.
        DisplayTransform brighter = ocio;
        brighter.set_exposure(1.0f);
        QVERIFY(brighter.revision() != ocio.revision());
        float px[3] = {0.18f, 0.18f, 0.18f};
        brighter.apply(px, 1);
        QVERIFY(std::abs(px[0] - srgb_encode(0.36f)) < 1e-3f);

        DisplayTransform raw = ocio;
        raw.set_display_view("sRGB", "Raw");
        float data[3] = {0.18f, 0.5f, 2.0f};
        raw.apply(data, 1);
        QVERIFY(std::abs(data[0] - 0.18f) < 1e-6f && std::abs(data[2] - 2.0f) < 1e-6f);
        QVERIFY_THROWS_EXCEPTION(Error, raw.set_display_view("sRGB", "NoSuchView"));

        // $OCIO first; a broken one is passed over with a note; then the fallback.
        QTemporaryDir dir;
        const std::string broken = dir.filePath("broken.ocio").toStdString();
        std::ofstream(broken) << "ocio_profile_version: 2\ncolorspaces: [oops\n";
        QVERIFY_THROWS_EXCEPTION(Error, DisplayTransform::from_config(broken));
        qputenv("OCIO", QByteArray::fromStdString(broken));
        const DisplayTransform shipped = DisplayTransform::create({kShippedConfig});
        QVERIFY(shipped.uses_ocio());
        QCOMPARE(shipped.config_path(), kShippedConfig);
        QCOMPARE(shipped.notes().size(), std::size_t{1});
        QVERIFY(shipped.notes()[0].find(broken) == 0);
        const DisplayTransform fallback =
            DisplayTransform::create({dir.filePath("missing.ocio").toStdString()});
        QVERIFY(!fallback.uses_ocio());
        QCOMPARE(fallback.notes().size(), std::size_t{2});
        QCOMPARE(fallback.description(), std::string("built-in sRGB curve"));
        qputenv("OCIO", kShippedConfig.string().c_str());
        QVERIFY(DisplayTransform::create({}).uses_ocio());
        qunsetenv("OCIO");
    }

    void display_modes() {
        ImageModel& m = model_;
        QVERIFY(!m.set_matte_list(kSphereList));
        const DisplayTransform transform = DisplayTransform::from_config(kShippedConfig);
        DisplayRenderer renderer;
        const auto matte = renderer.render(m, ViewMode::Matte, transform);
        QCOMPARE(renderer.effective_mode(), ViewMode::Matte);
        QCOMPARE(matte->width(), 960);
        QCOMPARE(matte->height(), 540);
        QCOMPARE(matte->at(kSphereX, kPickY), 0xffffffffu);  // coverage 1, white
        QCOMPARE(matte->at(kAsteriskX, kPickY), 0xff000000u);
        QCOMPARE(matte->at(10, 10), 0xff000000u);  // outside the data window
        // Cached while nothing changes.
        QCOMPARE(renderer.render(m, ViewMode::Matte, transform).get(), matte.get());

        // The sample's beauty is black, so the highlight shows only the tint.
        const auto highlight = renderer.render(m, ViewMode::Highlight, transform);
        QCOMPARE(renderer.effective_mode(), ViewMode::Highlight);
        QCOMPARE(highlight->at(kSphereX, kPickY), 0xff808000u);
        QCOMPARE(highlight->at(kAsteriskX, kPickY), 0xff000000u);

        const auto colours = renderer.render(m, ViewMode::Colors, transform);
        const FloatImage preview = m.preview(PreviewMode::Colors);
        float rgb[3] = {preview.at(kAsteriskX, kPickY, 0), preview.at(kAsteriskX, kPickY, 1),
                        preview.at(kAsteriskX, kPickY, 2)};
        transform.apply(rgb, 1);
        const std::uint32_t p = colours->at(kAsteriskX, kPickY);
        QVERIFY(std::abs(static_cast<int>((p >> 16) & 0xff) -
                         static_cast<int>(std::lround(rgb[0] * 255))) <= 1);
        QVERIFY(std::abs(static_cast<int>(p & 0xff) -
                         static_cast<int>(std::lround(rgb[2] * 255))) <= 1);
        // The selected sphere is highlighted: red and green pushed to 1.
        QCOMPARE(colours->at(kSphereX, kPickY) & 0x00ffff00u, 0x00ffff00u);

        // Edges differ from colours only near edges.
        const auto edges = renderer.render(m, ViewMode::Edges, transform);
        QCOMPARE(edges->at(kAsteriskX, kPickY), colours->at(kAsteriskX, kPickY));
        QVERIFY(edges->pixels != colours->pixels);
    }
};

QTEST_GUILESS_MAIN(TestViewerModel)
#include "test_viewer_model.moc"
