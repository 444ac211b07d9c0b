// cryptomatte dataset: COCO instances and label maps from renders. Every annotation's RLE is
// read by a decoder written here (support/coco_mask.h), apart from core's encoder, and must be
// exactly the pixels compute_labels gives its ID; the label PNGs likewise. Then categories,
// bad requests (exit 2 before any work), bad frames, and the refusal to mix two runs.
#include "support/coco_mask.h"
#include "support/fixtures.h"
#include "support/run_command.h"
#include "support/synthetic_exr.h"

#include <cryptomatte/file.h>
#include <cryptomatte/image_io.h>
#include <cryptomatte/labels.h>
#include <cryptomatte/rank_image.h>

#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputPart.h>
#include <ImfMultiPartInputFile.h>
#include <ImfStringAttribute.h>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdlib>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>

using namespace cryptomatte;
using namespace cryptomatte::test;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json read_json(const fs::path& path) {
    std::ifstream in(path);
    EXPECT_TRUE(in) << path;
    return json::parse(in);
}

// The winner of every pixel of the file's only type, as compute_labels decides it.
std::vector<Id> winners(const std::string& path, const std::string& type = {}) {
    const CryptomatteFile file = CryptomatteFile::open(path);
    const LabelMap map = compute_labels(file, file.type(type));
    std::vector<Id> ids(map.labels.size(), kBackgroundId);
    for (std::size_t i = 0; i < ids.size(); ++i)
        if (map.labels[i]) ids[i] = map.table[map.labels[i] - 1].id;
    return ids;
}

// Every annotation of image `image_id` decodes to exactly its ID's pixels, with COCO's area
// and box, and together they are every labelled pixel.
void expect_annotations_are_the_labels(const json& coco, int image_id, const std::vector<Id>& ids) {
    const json* image = nullptr;
    for (const json& i : coco["images"])
        if (i["id"] == image_id) image = &i;
    ASSERT_NE(image, nullptr);
    const int w = (*image)["width"], h = (*image)["height"];
    ASSERT_EQ(ids.size(), std::size_t(w) * h);
    std::vector<int> covered(ids.size(), 0);
    for (const json& a : coco["annotations"]) {
        if (a["image_id"] != image_id) continue;
        SCOPED_TRACE(a["name"].get<std::string>());
        EXPECT_EQ(a["iscrowd"], 0);
        EXPECT_EQ(a["segmentation"]["size"], json::array({h, w}));
        const Id id = *parse_hex32(a["cryptomatte_id"].get<std::string>());
        EXPECT_EQ(a["instance_id"], std::uint32_t(id));
        const std::vector<std::uint8_t> mask = decode_coco_mask(decode_coco_string(a["segmentation"]["counts"]), w, h);
        std::size_t area = 0, wrong = 0;
        int x0 = w, y0 = h, x1 = -1, y1 = -1;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const std::size_t p = std::size_t(y) * w + x;
                wrong += mask[p] != (ids[p] == id ? 1 : 0);
                if (!mask[p]) continue;
                ++area;
                ++covered[p];
                x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
            }
        EXPECT_EQ(wrong, 0u);
        EXPECT_EQ(a["area"], area);
        EXPECT_EQ(a["bbox"], json::array({x0, y0, x1 - x0 + 1, y1 - y0 + 1}));
    }
    for (std::size_t p = 0; p < ids.size(); ++p) ASSERT_EQ(covered[p], ids[p] == kBackgroundId ? 0 : 1) << p;
}

// The 16-bit label PNGs hold, per pixel, the index labels.json gives the winner's (ID, name).
void expect_label_maps_are_the_labels(const fs::path& dir, const std::string& name, const std::vector<Id>& ids) {
    const json labels = read_json(dir / "labels.json");
    std::map<int, Id> instance;
    std::map<int, int> category_of;
    for (const json& i : labels["instances"]) {
        instance[i["index"]] = *parse_hex32(i["cryptomatte_id"].get<std::string>());
        category_of[i["index"]] = i["category_index"];
    }
    const FloatImage instances = read_image(dir / "labels" / (name + ".instances.png"));
    const FloatImage categories = read_image(dir / "labels" / (name + ".categories.png"));
    ASSERT_EQ(instances.plane_size(), ids.size());
    std::size_t wrong = 0;
    for (std::size_t p = 0; p < ids.size(); ++p) {
        const int index = int(std::lround(instances.plane(0)[p] * 65535.0));
        const int category = int(std::lround(categories.plane(0)[p] * 65535.0));
        if (ids[p] == kBackgroundId) {
            wrong += index != 0 || category != 0;
            continue;
        }
        wrong += !instance.count(index) || instance[index] != ids[p] || category != category_of[index];
    }
    EXPECT_EQ(wrong, 0u);
}

// The panoptic PNG's segment ids (R + 256 G + 256² B) decode to one segment per pixel, each the
// segments_info entry of its winner's ID, with the area and box its pixels have.
void expect_panoptic_is_the_labels(const fs::path& dir, int image_id, const std::string& name,
                                   const std::vector<Id>& ids) {
    const json panoptic = read_json(dir / "panoptic.json");
    const json* annotation = nullptr;
    for (const json& a : panoptic["annotations"])
        if (a["image_id"] == image_id) annotation = &a;
    ASSERT_NE(annotation, nullptr);
    EXPECT_EQ((*annotation)["file_name"], name + ".png");
    std::map<int, Id> segment;
    for (const json& s : (*annotation)["segments_info"]) {
        EXPECT_GT(s["id"].get<int>(), 0);
        EXPECT_TRUE(segment.emplace(s["id"].get<int>(), *parse_hex32(s["cryptomatte_id"].get<std::string>())).second);
    }
    const FloatImage png = read_image(dir / "panoptic" / (name + ".png"));
    ASSERT_EQ(png.channels.size(), 3u);
    ASSERT_EQ(png.plane_size(), ids.size());
    const int w = png.window.width();
    std::map<int, std::array<int, 5>> seen;  // id -> area, x0, y0, x1, y1
    std::size_t wrong = 0;
    for (std::size_t p = 0; p < ids.size(); ++p) {
        int id = 0;
        for (int c = 0; c < 3; ++c) id += int(std::lround(png.plane(std::size_t(c))[p] * 255.0)) << (8 * c);
        if (ids[p] == kBackgroundId) {
            wrong += id != 0;
            continue;
        }
        wrong += !segment.count(id) || segment[id] != ids[p];
        const int x = int(p % std::size_t(w)), y = int(p / std::size_t(w));
        auto [it, fresh] = seen.emplace(id, std::array<int, 5>{0, x, y, x, y});
        std::array<int, 5>& s = it->second;
        ++s[0];
        s[1] = std::min(s[1], x), s[2] = std::min(s[2], y), s[3] = std::max(s[3], x), s[4] = std::max(s[4], y);
    }
    EXPECT_EQ(wrong, 0u);
    for (const json& s : (*annotation)["segments_info"]) {
        const std::array<int, 5>& b = seen.at(s["id"].get<int>());
        EXPECT_EQ(s["area"], b[0]);
        EXPECT_EQ(s["bbox"], json::array({b[1], b[2], b[3] - b[1] + 1, b[4] - b[2] + 1}));
        EXPECT_EQ(s["iscrowd"], 0);
    }
    EXPECT_EQ(seen.size(), (*annotation)["segments_info"].size());
}

}  // namespace

TEST(CliDataset, CocoAndLabelsOfTwoSamplesAreExactlyTheirLabelMaps) {
    TempDir dir;
    const fs::path out = dir / "ds";
    const CommandResult r =
        cli({"dataset", kCornell, kSpecial, "-o", out.string(), "--formats", "coco,labels,panoptic", "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // Cornell's 7 names and special_chars' 4 each win pixels.
    EXPECT_EQ(r.out, out.string() + ": 2 images, 11 annotations of 11 instances in 1 categories\n");
    const json coco = read_json(out / "instances.json");
    ASSERT_EQ(coco["images"].size(), 2u);
    EXPECT_EQ(coco["images"][0]["file_name"], "cornellBox_CryptoWildcard.0001.png");
    EXPECT_EQ(coco["images"][1]["id"], 2);
    EXPECT_EQ(coco["categories"], json::parse(R"([{"id": 1, "name": "object", "supercategory": ""}])"));
    // Annotation ids run from 1 in image order.
    for (std::size_t i = 0; i < coco["annotations"].size(); ++i) EXPECT_EQ(coco["annotations"][i]["id"], i + 1);
    expect_annotations_are_the_labels(coco, 1, winners(kCornell));
    expect_annotations_are_the_labels(coco, 2, winners(kSpecial));
    expect_label_maps_are_the_labels(out, "cornellBox_CryptoWildcard.0001", winners(kCornell));
    expect_label_maps_are_the_labels(out, "special_chars", winners(kSpecial));
    expect_panoptic_is_the_labels(out, 1, "cornellBox_CryptoWildcard.0001", winners(kCornell));
    expect_panoptic_is_the_labels(out, 2, "special_chars", winners(kSpecial));
    EXPECT_EQ(read_json(out / "panoptic.json")["categories"],
              json::parse(R"([{"id": 1, "name": "object", "supercategory": "", "isthing": 1}])"));

    // The uncompressed form says the same runs.
    const fs::path counts = dir / "counts";
    ASSERT_EQ(cli({"dataset", kCornell, "-o", counts.string(), "--rle", "counts", "-q"}).exit_code, 0);
    const json plain = read_json(counts / "instances.json");
    for (std::size_t i = 0; i < plain["annotations"].size(); ++i)
        EXPECT_EQ(plain["annotations"][i]["segmentation"]["counts"].get<std::vector<std::uint32_t>>(),
                  decode_coco_string(coco["annotations"][i]["segmentation"]["counts"]));
}

TEST(CliDataset, CategoriesFromAMapTheFirstMatchWinning) {
    TempDir dir;
    std::ofstream(dir / "map.json") << R"({"sphere*": "ball", "rect_*, Rect_*, -Rect_]_left": "wall", "*": "other"})";
    const fs::path out = dir / "ds";
    const CommandResult r = cli({"dataset", kCornell, "-o", out.string(), "--categories", (dir / "map.json").string(), "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json coco = read_json(out / "instances.json");
    EXPECT_EQ(coco["categories"], json::parse(R"([{"id": 1, "name": "ball", "supercategory": ""},
        {"id": 2, "name": "wall", "supercategory": ""}, {"id": 3, "name": "other", "supercategory": ""}])"));
    std::map<std::string, int> category;
    for (const json& a : coco["annotations"]) category[a["name"]] = a["category_id"];
    EXPECT_EQ(category.at("sphere_?_2"), 1);
    EXPECT_EQ(category.at("rect_[_top"), 2);
    EXPECT_EQ(category.at("Rect_]_left"), 3);  // excluded from the walls, so the next entry's
    EXPECT_EQ(category.at("has_*_asterisk"), 3);

    // Without the catch-all, the names no entry selects are left out, and said.
    std::ofstream(dir / "walls.json") << R"({"rect_*, Rect_*": "wall"})";
    const fs::path walls = dir / "walls";
    const CommandResult w = cli({"dataset", kCornell, "-o", walls.string(), "--categories", (dir / "walls.json").string(), "-q"});
    ASSERT_EQ(w.exit_code, 0) << w.err;
    const json only = read_json(walls / "instances.json");
    EXPECT_EQ(only["annotations"].size(), 4u);
    EXPECT_NE(w.out.find(walls.string() + ": 3 instances in no category of " + (dir / "walls.json").string() + " left out\n"),
              std::string::npos)
        << w.out;
}

TEST(CliDataset, CategoriesFromNamespacesAndInstancesStableAcrossFrames) {
    // Two frames of a sequence: the same names in other places, and one only in the second.
    TempDir dir;
    for (int f : {1, 2}) {
        SyntheticExr spec;
        spec.display = spec.data = Box{0, 0, 9, 5};
        spec.pixel = [f](int x, int) -> RankList {
            if (x < 3 + f) return {{id_from_name("rocks:rock_1"), 1.0f}};
            if (x < 7) return {{id_from_name("/garden/flowers/flower_3"), 0.75f}};
            return f == 2 ? RankList{{id_from_name("bunny"), 1.0f}} : RankList{};
        };
        spec.with_metadata(manifest_of({"rocks:rock_1", "/garden/flowers/flower_3", "bunny"}));
        write_exr(dir / fmt::format("shot.{:04d}.exr", f), spec);
    }
    const fs::path out = dir / "ds";
    const CommandResult r = cli({"dataset", (dir / "shot.####.exr").string(), "-o", out.string(), "--categories-from",
                                 "namespace", "--formats", "coco,labels", "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json coco = read_json(out / "instances.json");
    EXPECT_EQ(coco["images"][1]["frame"], 2);
    // Categories the names bring, sorted.
    EXPECT_EQ(coco["categories"], json::parse(R"([{"id": 1, "name": "/garden/flowers", "supercategory": ""},
        {"id": 2, "name": "object", "supercategory": ""}, {"id": 3, "name": "rocks", "supercategory": ""}])"));
    std::map<std::string, std::vector<json>> by_name;
    for (const json& a : coco["annotations"]) by_name[a["name"]].push_back(a);
    ASSERT_EQ(by_name["rocks:rock_1"].size(), 2u);
    EXPECT_EQ(by_name["rocks:rock_1"][0]["instance_id"], by_name["rocks:rock_1"][1]["instance_id"]);
    EXPECT_EQ(by_name["rocks:rock_1"][0]["instance_id"], std::uint32_t(id_from_name("rocks:rock_1")));
    EXPECT_EQ(by_name["rocks:rock_1"][0]["area"], 4 * 6);
    EXPECT_EQ(by_name["rocks:rock_1"][1]["area"], 5 * 6);
    EXPECT_EQ(by_name["bunny"].size(), 1u);
    EXPECT_EQ(by_name["bunny"][0]["category_id"], 2);
    for (int f : {1, 2}) {
        const std::string path = (dir / fmt::format("shot.{:04d}.exr", f)).string();
        expect_annotations_are_the_labels(coco, f, winners(path));
        expect_label_maps_are_the_labels(out, fmt::format("shot.{:04d}", f), winners(path));
    }
    // --min-area 25: only the second frame's rock (30 pixels) stays; the first's (24), the
    // flowers (18 and 12) and the bunny (18) go, and are said.
    const fs::path big = dir / "big";
    const CommandResult m = cli({"dataset", (dir / "shot.####.exr").string(), "-o", big.string(), "--min-area", "25", "-q"});
    ASSERT_EQ(m.exit_code, 0) << m.err;
    EXPECT_EQ(m.out, big.string() + ": 2 images, 1 annotations of 1 instances in 1 categories\n" + big.string() +
                         ": 4 instances under --min-area 25 left out\n");
}

TEST(CliDataset, BadRequestsAreUsageErrorsBeforeAnyWork) {
    TempDir dir;
    const fs::path out = dir / "ds";
    std::ofstream(dir / "bad.json") << R"({"\"tree": "vegetation"})";
    const CommandResult map = cli({"dataset", kCornell, "-o", out.string(), "--categories", (dir / "bad.json").string()});
    EXPECT_EQ(map.exit_code, 2);
    EXPECT_EQ(map.err, "cryptomatte: error: dataset: " + (dir / "bad.json").string() +
                           ": categories: \"\"tree\": matte list: unterminated quote at column 1; see 'cryptomatte "
                           "dataset --help'\n");
    const CommandResult missing = cli({"dataset", kCornell, "-o", out.string(), "--categories", (dir / "none.json").string()});
    EXPECT_EQ(missing.exit_code, 2);
    EXPECT_NE(missing.err.find((dir / "none.json").string() + ": categories: cannot be read"), std::string::npos);
    const CommandResult formats = cli({"dataset", kCornell, "-o", out.string(), "--formats", "coco,yolo"});
    EXPECT_EQ(formats.exit_code, 2);
    EXPECT_NE(formats.err.find("--formats: 'yolo' is not a format: coco, labels, panoptic or soft, comma-separated"),
              std::string::npos)
        << formats.err;
    const CommandResult select = cli({"dataset", kCornell, "-o", out.string(), "--select", "\"open"});
    EXPECT_EQ(select.exit_code, 2);
    EXPECT_FALSE(fs::exists(out));
}

TEST(CliDataset, AFrameWithoutTheTypeIsABadFrameAndTheRestGoOn) {
    TempDir dir;
    SyntheticExr object;
    object.pixel = [](int x, int) -> RankList { return x < 4 ? RankList{{kA, 1.0f}} : RankList{}; };
    object.with_metadata(manifest_of({"a"}));
    write_exr(dir / "shot.0001.exr", object);
    SyntheticExr material = object;
    material.type_name = "CryptoMaterial";
    material.with_metadata(manifest_of({"a"}));
    write_exr(dir / "shot.0002.exr", material);
    const fs::path out = dir / "ds";
    const CommandResult r = cli({"dataset", (dir / "shot.####.exr").string(), "-o", out.string(), "-l", "CryptoObject", "-q"});
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("1 of 2 frames failed"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("shot.0002.exr"), std::string::npos) << r.err;
    const json coco = read_json(out / "instances.json");
    ASSERT_EQ(coco["images"].size(), 1u);
    EXPECT_EQ(coco["annotations"].size(), 1u);
}

TEST(CliDataset, AFolderHoldingADatasetIsRefusedUnlessOverwrittenOrResumed) {
    TempDir dir;
    const fs::path out = dir / "ds";
    ASSERT_EQ(cli({"dataset", kCornell, "-o", out.string(), "-q"}).exit_code, 0);
    const CommandResult again = cli({"dataset", kSpecial, "-o", out.string(), "-q"});
    EXPECT_EQ(again.exit_code, 2);
    EXPECT_EQ(again.err, "cryptomatte: error: dataset: " + out.string() +
                             ": holds a dataset already; --overwrite replaces it, --skip-existing resumes it; see "
                             "'cryptomatte dataset --help'\n");
    EXPECT_EQ(read_json(out / "instances.json")["images"][0]["file_name"], "cornellBox_CryptoWildcard.0001.png");
    // A file of someone else's in the folder stays.
    std::ofstream(out / "notes.txt") << "mine";
    const CommandResult replaced = cli({"dataset", kSpecial, "-o", out.string(), "--overwrite", "-q"});
    ASSERT_EQ(replaced.exit_code, 0) << replaced.err;
    EXPECT_TRUE(fs::exists(out / "notes.txt"));
    EXPECT_FALSE(fs::exists(out / "cryptomatte-frames" / "cornellBox_CryptoWildcard.0001.json"));
    const json coco = read_json(out / "instances.json");
    ASSERT_EQ(coco["images"].size(), 1u);
    EXPECT_EQ(coco["images"][0]["file_name"], "special_chars.png");
    // Resumed: the finished frame is kept, the new one annotated, the whole assembled again.
    const CommandResult resumed = cli({"dataset", kSpecial, kCornell, "-o", out.string(), "--skip-existing", "-q"});
    ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
    EXPECT_NE(resumed.err.find("special_chars.json: exists and is complete; skipped (--skip-existing)"), std::string::npos);
    EXPECT_EQ(read_json(out / "instances.json")["images"].size(), 2u);
    // A record cut short is annotated again, not trusted.
    std::ofstream(out / "cryptomatte-frames" / "special_chars.json") << "{\"version\": 1, \"image_";
    const CommandResult repaired = cli({"dataset", kSpecial, kCornell, "-o", out.string(), "--skip-existing", "-q"});
    ASSERT_EQ(repaired.exit_code, 0) << repaired.err;
    EXPECT_NE(repaired.err.find("special_chars.json: not resumed (dataset frame record: [json.exception.parse_error"),
              std::string::npos)
        << repaired.err;
    EXPECT_NE(repaired.err.find("; annotated again\n"), std::string::npos);
    EXPECT_EQ(read_json(out / "cryptomatte-frames" / "special_chars.json")["name"], "special_chars");
    EXPECT_EQ(read_json(out / "instances.json")["images"].size(), 2u);
}

TEST(CliDataset, AResumedRunTakesItsOwnOrderAndSettingsAndLeavesNothingStale) {
    TempDir dir;
    const fs::path out = dir / "ds";
    ASSERT_EQ(cli({"dataset", kSpecial, "-o", out.string(), "--formats", "coco,labels", "-q"}).exit_code, 0);
    // Another order: image ids are the places in this run's list, not the first run's.
    const CommandResult order = cli({"dataset", kCornell, kSpecial, "-o", out.string(), "--skip-existing", "-q"});
    ASSERT_EQ(order.exit_code, 0) << order.err;
    const json coco = read_json(out / "instances.json");
    EXPECT_EQ(coco["images"][0]["file_name"], "cornellBox_CryptoWildcard.0001.png");
    EXPECT_EQ(coco["images"][1]["file_name"], "special_chars.png");
    EXPECT_EQ(coco["images"][1]["id"], 2);
    expect_annotations_are_the_labels(coco, 2, winners(kSpecial));
    // coco alone this time: the first run's label maps and labels.json go.
    EXPECT_FALSE(fs::exists(out / "labels.json"));
    EXPECT_FALSE(fs::exists(out / "labels" / "special_chars.instances.png"));
    // Other settings: the records are made again, never mixed.
    const CommandResult other = cli({"dataset", kCornell, kSpecial, "-o", out.string(), "--skip-existing", "--min-area",
                                     "1000000", "-q"});
    ASSERT_EQ(other.exit_code, 0) << other.err;
    EXPECT_NE(other.err.find("special_chars.json: made from " + kSpecial + " or with other settings; annotated again"),
              std::string::npos)
        << other.err;
    EXPECT_EQ(read_json(out / "instances.json")["annotations"].size(), 0u);
    // A frame dropped from the list takes its record with it.
    ASSERT_EQ(cli({"dataset", kCornell, "-o", out.string(), "--overwrite", "-q"}).exit_code, 0);
    EXPECT_FALSE(fs::exists(out / "cryptomatte-frames" / "special_chars.json"));
}

TEST(CliDataset, AnOverwriteThatFailsLeavesTheOldDatasetWhole) {
    TempDir dir;
    const fs::path out = dir / "ds";
    ASSERT_EQ(cli({"dataset", kCornell, "-o", out.string(), "-q"}).exit_code, 0);
    const std::string before = [&] {
        std::ifstream in(out / "instances.json");
        return std::string(std::istreambuf_iterator<char>(in), {});
    }();
    const CommandResult r = cli({"dataset", kCornell, "-o", out.string(), "--overwrite", "-l", "Nope", "-q"});
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("no frame annotated; nothing written"), std::string::npos) << r.err;
    std::ifstream in(out / "instances.json");
    EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), before);
}

TEST(CliDataset, ACoverageThatIsNotFiniteIsWrittenAsNull) {
    TempDir dir;
    SyntheticExr spec;
    spec.pixel = [](int x, int) -> RankList {
        return x == 0 ? RankList{{kA, std::numeric_limits<float>::infinity()}} : RankList{{kB, 1.0f}};
    };
    spec.with_metadata(manifest_of({"a", "b"}));
    write_exr(dir / "inf.exr", spec);
    const fs::path out = dir / "ds";
    const CommandResult r = cli({"dataset", (dir / "inf.exr").string(), "-o", out.string(), "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json coco = read_json(out / "instances.json");
    std::map<std::string, json> by_name;
    for (const json& a : coco["annotations"]) by_name[a["name"]] = a;
    EXPECT_TRUE(by_name.at("a")["coverage"].is_null());
    EXPECT_EQ(by_name.at("a")["area"], 6);
    EXPECT_EQ(by_name.at("b")["coverage"], 42.0);
}

namespace {

std::string file_text(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    EXPECT_TRUE(in) << path;
    return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

TEST(CliDataset, ShardsMergedAreTheWholeRunByteForByte) {
    // Five frames, one of them other names: shard 1/2 takes frames 1, 3, 5 and 2/2 frames 2, 4.
    TempDir dir;
    for (int f = 1; f <= 5; ++f)
        fs::copy_file(f == 3 ? kSpecial : kCornell, dir / fmt::format("shot.{:04d}.exr", f));
    const std::string pattern = (dir / "shot.####.exr").string();
    const auto run = [&](std::vector<std::string> args) {
        const CommandResult r = cli(args);
        EXPECT_EQ(r.exit_code, 0) << r.err;
        return r;
    };
    run({"dataset", pattern, "-o", (dir / "whole").string(), "--formats", "coco,labels,panoptic", "-q"});
    const CommandResult one = run({"dataset", pattern, "-o", (dir / "one").string(), "--shard", "1/2", "-q"});
    EXPECT_EQ(one.out, (dir / "one").string() + ": 3 images, 18 annotations of 11 instances in 1 categories\n");
    run({"dataset", pattern, "-o", (dir / "two").string(), "--shard", "2/2", "--formats", "labels", "-q"});
    // A shard's images keep their ids in the whole list.
    EXPECT_EQ(read_json(dir / "one" / "instances.json")["images"][1]["id"], 3);
    const CommandResult merged = run({"dataset", "merge", (dir / "one").string(), (dir / "two").string(), "-o",
                                      (dir / "merged").string(), "--formats", "coco,labels,panoptic"});
    EXPECT_EQ(merged.out,
              (dir / "merged").string() + ": 5 images, 32 annotations of 11 instances in 1 categories, from 2 shards\n");
    std::vector<fs::path> files = {"instances.json", "labels.json", "panoptic.json"};
    for (int f = 1; f <= 5; ++f) {
        files.push_back(fs::path("panoptic") / fmt::format("shot.{:04d}.png", f));
        files.push_back(fs::path("labels") / fmt::format("shot.{:04d}.instances.png", f));
        files.push_back(fs::path("labels") / fmt::format("shot.{:04d}.categories.png", f));
        files.push_back(fs::path("cryptomatte-frames") / fmt::format("shot.{:04d}.json", f));
    }
    for (const fs::path& f : files) EXPECT_EQ(file_text(dir / "merged" / f), file_text(dir / "whole" / f)) << f;
    // Shards of other settings, or the same frames twice, are refused.
    run({"dataset", pattern, "-o", (dir / "small").string(), "--shard", "2/2", "--min-area", "50", "-q"});
    const CommandResult other = cli({"dataset", "merge", (dir / "one").string(), (dir / "small").string(), "-o",
                                     (dir / "bad").string()});
    EXPECT_EQ(other.exit_code, 1);
    EXPECT_EQ(other.err, "cryptomatte: error: " + (dir / "small").string() +
                             ": frame shot.0002 was annotated with other settings than frame shot.0001 of " +
                             (dir / "one").string() + "\n");
    const CommandResult twice = cli({"dataset", "merge", (dir / "one").string(), (dir / "whole").string(), "-o",
                                     (dir / "bad").string()});
    EXPECT_EQ(twice.exit_code, 1);
    EXPECT_NE(twice.err.find("frame shot.0001 is in " + (dir / "one").string() + " too"), std::string::npos) << twice.err;
    // Options that annotate frames are refused before a merge, not ignored.
    const CommandResult early = cli({"dataset", "--min-area", "5", "merge", (dir / "one").string(), "-o",
                                     (dir / "bad").string()});
    EXPECT_EQ(early.exit_code, 2);
    EXPECT_NE(early.err.find("merge: --min-area is for annotating frames; the shards' records say how they were "
                             "annotated"),
              std::string::npos)
        << early.err;
    // A shard left out: refused, naming the frames missing, and nothing written.
    const CommandResult part = cli({"dataset", "merge", (dir / "one").string(), "-o", (dir / "bad").string()});
    EXPECT_EQ(part.exit_code, 1);
    EXPECT_EQ(part.err, "cryptomatte: error: " + (dir / "bad").string() +
                            ": the shards hold 3 of the run's 5 frames; missing image ids 2, 4 (a shard left out, cut "
                            "short, or frames that failed)\n");
    for (const char* text : {"3/2", "1/-1", "+1/1", "1/", "0/3", "1/2/3"}) {
        const CommandResult shard = cli({"dataset", pattern, "-o", (dir / "bad").string(), "--shard", text});
        EXPECT_EQ(shard.exit_code, 2) << text;
        EXPECT_NE(shard.err.find(std::string("--shard: '") + text + "' is not I/N with 1 <= I <= N"), std::string::npos)
            << shard.err;
    }
    EXPECT_FALSE(fs::exists(dir / "bad"));
    // More shards than frames: the last holds none, which is no failure, and merges as nothing.
    const CommandResult none = run({"dataset", pattern, "-o", (dir / "none").string(), "--shard", "6/6", "-q"});
    EXPECT_EQ(none.out, (dir / "none").string() + ": shard 6/6 of 5 frames holds none\n");
}

#ifdef CRYPTOMATTE_RENDER
namespace {

const fs::path kScenes = fs::path(CRYPTOMATTE_SOURCE_DIR) / "samples/scenes";

void render(const fs::path& scene, const fs::path& exr, std::vector<std::string> more = {}) {
    std::vector<std::string> args = {scene.string(), "-o", exr.string(), "--quiet"};
    args.insert(args.end(), more.begin(), more.end());
    const CommandResult r = run_command(CRYPTOMATTE_RENDER, args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
}

// The overlap of [a0, a1] and [b0, b1].
double overlap(double a0, double a1, double b0, double b1) { return std::max(0.0, std::min(a1, b1) - std::max(a0, b0)); }

}  // namespace

TEST(CliDataset, RendersOfEveryBundledSceneAsASequence) {
    TempDir dir;
    const std::vector<std::string> scenes = {"assets", "dof", "grass", "motion", "stress"};
    for (std::size_t i = 0; i < scenes.size(); ++i)
        render(kScenes / (scenes[i] + ".json"), dir / fmt::format("shot.{:04d}.exr", i + 1), {"--resolution", "64x36"});
    const fs::path out = dir / "ds";
    const CommandResult r = cli({"dataset", (dir / "shot.####.exr").string(), "-o", out.string(), "-l", "CryptoObject",
                                 "--formats", "coco,labels,panoptic", "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json coco = read_json(out / "instances.json");
    ASSERT_EQ(coco["images"].size(), scenes.size());
    for (std::size_t i = 0; i < scenes.size(); ++i) {
        SCOPED_TRACE(scenes[i]);
        const std::string path = (dir / fmt::format("shot.{:04d}.exr", i + 1)).string();
        expect_annotations_are_the_labels(coco, int(i) + 1, winners(path, "CryptoObject"));
        expect_label_maps_are_the_labels(out, fmt::format("shot.{:04d}", i + 1), winners(path, "CryptoObject"));
        expect_panoptic_is_the_labels(out, int(i) + 1, fmt::format("shot.{:04d}", i + 1), winners(path, "CryptoObject"));
    }
    EXPECT_GT(coco["annotations"].size(), 100u);  // stress alone holds hundreds
}

TEST(CliDataset, HardMasksAreTheExactCoverageThresholdedOnAnAnalyticScene) {
    // A 32 x 32 pinhole of 90 degrees: at depth 16 a pixel is 1 unit, at depth 8 half of one.
    // Quad a covers whole pixels; b has edges inside pixels; c, in front, covers part of b. The
    // scanline method's box-filtered coverage is each visible area exactly, so a pixel's winner
    // is the largest of these areas, computed here from the rectangles.
    struct Rect {
        const char* name;
        double x0, y0, x1, y1;  // pixels
        double depth;
    };
    const Rect rects[] = {{"a", 4, 4, 12, 20, 16}, {"b", 18.3, 6.2, 27.6, 14.7, 16}, {"c", 22.5, 10.5, 30.25, 20, 8}};
    json objects = json::array();
    for (const Rect& q : rects) {
        const double unit = q.depth / 16.0;
        objects.push_back({{"name", q.name},
                           {"material", "m"},
                           {"quad", {{"size", {(q.x1 - q.x0) * unit, (q.y1 - q.y0) * unit}}}},
                           {"transform",
                            {{"translate",
                              {(0.5 * (q.x0 + q.x1) - 16) * unit, (16 - 0.5 * (q.y0 + q.y1)) * unit, -q.depth}}}}});
    }
    const json scene = {{"camera", {{"resolution", {32, 32}}, {"position", {0, 0, 0}}, {"look_at", {0, 0, -1}}, {"fov", 90}}},
                        {"render", {{"filter", {{"type", "box"}, {"width", 1}}}, {"types", {"CryptoObject"}}}},
                        {"materials", {{{"name", "m"}, {"colour", {0.5, 0.5, 0.5}}}}},
                        {"objects", objects}};
    TempDir dir;
    std::ofstream(dir / "scene.json") << scene.dump();
    render(dir / "scene.json", dir / "exact.exr");
    const fs::path out = dir / "ds";
    const CommandResult r = cli({"dataset", (dir / "exact.exr").string(), "-o", out.string(), "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json coco = read_json(out / "instances.json");
    // The thresholded exact coverage: per pixel, the largest visible area, the background's too.
    std::map<std::string, std::vector<std::uint8_t>> truth;
    for (const Rect& q : rects) truth[q.name].assign(32 * 32, 0);
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            const auto area = [&](const Rect& q) { return overlap(x, x + 1, q.x0, q.x1) * overlap(y, y + 1, q.y0, q.y1); };
            const Rect& a = rects[0];
            const Rect& b = rects[1];
            const Rect& c = rects[2];
            const Rect bc{"", std::max(b.x0, c.x0), std::max(b.y0, c.y0), std::min(b.x1, c.x1), std::min(b.y1, c.y1), 0};
            const double visible[3] = {area(a), area(b) - area(bc), area(c)};
            const double background = 1.0 - visible[0] - visible[1] - visible[2];
            int best = -1;
            double most = background;
            for (int k = 0; k < 3; ++k)
                if (visible[k] > most + 1e-9) best = k, most = visible[k];
            if (best >= 0) truth[rects[best].name][std::size_t(y) * 32 + x] = 1;
        }
    ASSERT_EQ(coco["annotations"].size(), 3u);
    for (const json& ann : coco["annotations"]) {
        const std::string name = ann["name"];
        SCOPED_TRACE(name);
        const std::vector<std::uint8_t> mask = decode_coco_mask(decode_coco_string(ann["segmentation"]["counts"]), 32, 32);
        std::size_t both = 0, either = 0;
        for (std::size_t p = 0; p < mask.size(); ++p) {
            both += mask[p] && truth[name][p];
            either += mask[p] || truth[name][p];
        }
        ASSERT_GT(either, 0u);
        EXPECT_EQ(both, either) << "IoU " << double(both) / double(either);
    }
    // The corners of b: (18, 6) is 0.7 x 0.8 = 0.56 of b, so b's; (27, 14) is 0.6 x 0.7 = 0.42, the background's.
    EXPECT_EQ(truth["b"][6 * 32 + 18], 1);
    EXPECT_EQ(truth["b"][14 * 32 + 27], 0);
}

namespace {

// Each ID's coverage at every pixel, summed over the ranks here, apart from core's mattes.
std::map<Id, std::vector<double>> coverage_by_id(const std::string& path, const std::string& type) {
    const CryptomatteFile file = CryptomatteFile::open(path);
    const RankImage ranks = read_ranks(file, file.type(type));
    const Box w = ranks.window();
    std::map<Id, std::vector<double>> out;
    for (int y = w.ymin; y <= w.ymax; ++y)
        for (int x = w.xmin; x <= w.xmax; ++x)
            for (std::size_t r = 0; r < ranks.rank_count(); ++r) {
                const Id id = ranks.id_at(x, y, r);
                if (id == kBackgroundId) continue;
                std::vector<double>& plane = out[id];
                plane.resize(std::size_t(w.width()) * w.height());
                plane[std::size_t(y - w.ymin) * w.width() + (x - w.xmin)] += ranks.coverage_at(x, y, r);
            }
    return out;
}

// The smallest box holding every pixel of `plane` (w wide) that is not 0, as COCO's [x, y, w, h].
json box_of(const std::vector<double>& plane, int w) {
    int x0 = w, y0 = int(plane.size()), x1 = -1, y1 = -1;
    for (std::size_t p = 0; p < plane.size(); ++p)
        if (plane[p] != 0) {
            const int x = int(p % std::size_t(w)), y = int(p / std::size_t(w));
            x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
        }
    return json::array({x0, y0, x1 - x0 + 1, y1 - y0 + 1});
}

}  // namespace

TEST(CliDataset, SoftMasksAreEachInstancesCoverageOverItsBox) {
    TempDir dir;
    const fs::path exr = dir / "shot.exr";
    render(kScenes / "assets.json", exr, {"--resolution", "64x36"});
    const std::map<Id, std::vector<double>> truth = coverage_by_id(exr.string(), "CryptoObject");
    const int w = 64;

    // EXR: one part per instance, named by its ID, holding its coverage over its box exactly.
    const fs::path out = dir / "ds";
    const CommandResult r = cli({"dataset", exr.string(), "-o", out.string(), "-l", "CryptoObject", "--formats",
                                 "coco,soft", "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json coco = read_json(out / "instances.json");
    ASSERT_EQ(coco["annotations"].size(), 7u);
    Imf::MultiPartInputFile file((out / "soft" / "shot.exr").c_str());
    ASSERT_EQ(file.parts(), 7);
    std::map<std::string, int> part_of;
    for (int p = 0; p < file.parts(); ++p) part_of[file.header(p).name()] = p;
    for (const json& a : coco["annotations"]) {
        const std::string hex = a["cryptomatte_id"];
        SCOPED_TRACE(a["name"].get<std::string>());
        const std::vector<double>& plane = truth.at(*parse_hex32(hex));
        EXPECT_EQ(a["soft_mask"], json({{"file", "soft/shot.exr"}, {"bbox", box_of(plane, w)}, {"part", hex}}));
        ASSERT_TRUE(part_of.count(hex));
        const Imf::Header& header = file.header(part_of[hex]);
        EXPECT_EQ(header.typedAttribute<Imf::StringAttribute>("instance").value(), a["name"].get<std::string>());
        const Imath::Box2i box = header.dataWindow();
        const json bbox = a["soft_mask"]["bbox"];
        EXPECT_EQ(json::array({box.min.x, box.min.y, box.max.x - box.min.x + 1, box.max.y - box.min.y + 1}), bbox);
        const int bw = box.max.x - box.min.x + 1, bh = box.max.y - box.min.y + 1;
        std::vector<float> pixels(std::size_t(bw) * bh);
        Imf::FrameBuffer fb;
        fb.insert("A", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(pixels.data() - box.min.x - std::ptrdiff_t(box.min.y) * bw),
                                  sizeof(float), sizeof(float) * bw));
        Imf::InputPart part(file, part_of[hex]);
        part.setFrameBuffer(fb);
        part.readPixels(box.min.y, box.max.y);
        double wrong = 0;
        for (int y = 0; y < bh; ++y)
            for (int x = 0; x < bw; ++x)
                wrong = std::max(wrong, std::abs(pixels[std::size_t(y) * bw + x] -
                                                 plane[std::size_t(y + box.min.y) * w + x + box.min.x]));
        EXPECT_LT(wrong, 1e-6);  // summed in float by core, in double here
    }

    // 16-bit PNGs: one per instance, the same boxes, k / 65535 nearest its coverage.
    const fs::path png = dir / "png";
    ASSERT_EQ(cli({"dataset", exr.string(), "-o", png.string(), "-l", "CryptoObject", "--formats", "coco,soft",
                   "--soft-format", "png", "-q"}).exit_code, 0);
    const json png_coco = read_json(png / "instances.json");  // held: the loop ranges over a part of it
    for (const json& a : png_coco["annotations"]) {
        const std::string hex = a["cryptomatte_id"];
        const std::vector<double>& plane = truth.at(*parse_hex32(hex));
        EXPECT_EQ(a["soft_mask"], json({{"file", "soft/shot/" + hex + ".png"}, {"bbox", box_of(plane, w)}}));
        const FloatImage mask = read_image(png / "soft" / "shot" / (hex + ".png"));
        const json bbox = a["soft_mask"]["bbox"];
        ASSERT_EQ(mask.window.width(), bbox[2].get<int>());
        ASSERT_EQ(mask.window.height(), bbox[3].get<int>());
        double wrong = 0;
        for (int y = 0; y < mask.window.height(); ++y)
            for (int x = 0; x < mask.window.width(); ++x) {
                const double v = std::clamp(plane[std::size_t(y + bbox[1].get<int>()) * w + x + bbox[0].get<int>()], 0.0, 1.0);
                wrong = std::max(wrong, std::abs(mask.at(mask.window.xmin + x, mask.window.ymin + y) - v));
            }
        EXPECT_LE(wrong, 0.5 / 65535 + 1e-6) << hex;
    }

    // The dataset's soft masks are hard links to the frame's own, staged beside its record.
    const std::string before = file_text(out / "soft" / "shot.exr");
    EXPECT_EQ(file_text(out / "cryptomatte-frames" / "shot.soft.exr"), before);
    // Resumed: a published file gone is published again from the record's.
    fs::remove(out / "soft" / "shot.exr");
    const CommandResult kept = cli({"dataset", exr.string(), "-o", out.string(), "-l", "CryptoObject", "--formats",
                                    "coco,soft", "--skip-existing", "-q"});
    ASSERT_EQ(kept.exit_code, 0) << kept.err;
    EXPECT_NE(kept.err.find("shot.json: exists and is complete; skipped (--skip-existing)"), std::string::npos);
    EXPECT_EQ(file_text(out / "soft" / "shot.exr"), before);
    // A frame whose own soft masks went missing is annotated again, and they come back.
    fs::remove(out / "cryptomatte-frames" / "shot.soft.exr");
    const CommandResult resumed = cli({"dataset", exr.string(), "-o", out.string(), "-l", "CryptoObject", "--formats",
                                       "coco,soft", "--skip-existing", "-q"});
    ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
    EXPECT_EQ(resumed.err, "cryptomatte: " + (out / "cryptomatte-frames" / "shot.json").string() +
                               ": its soft masks or image are missing; annotated again\n");
    EXPECT_EQ(file_text(out / "soft" / "shot.exr"), before);
    // A render made again since its record is not resumed from.
    fs::last_write_time(exr, fs::last_write_time(exr) + std::chrono::hours(1));
    const CommandResult again = cli({"dataset", exr.string(), "-o", out.string(), "-l", "CryptoObject", "--formats",
                                     "coco,soft", "--skip-existing", "-q"});
    ASSERT_EQ(again.exit_code, 0) << again.err;
    EXPECT_EQ(again.err, "cryptomatte: " + (out / "cryptomatte-frames" / "shot.json").string() + ": " + exr.string() +
                             " was rendered again since; annotated again\n");
    // A frame without instances has no soft masks, and is no failure.
    const CommandResult none = cli({"dataset", exr.string(), "-o", (dir / "none").string(), "-l", "CryptoObject",
                                    "--formats", "coco,soft", "-s", "nothing_is_called_this", "-q"});
    EXPECT_EQ(none.exit_code, 0) << none.err;
    EXPECT_EQ(read_json(dir / "none" / "instances.json")["annotations"].size(), 0u);
    EXPECT_FALSE(fs::exists(dir / "none" / "soft" / "shot.exr"));
    // Again without soft masks: they are no longer part of the dataset, and go.
    ASSERT_EQ(cli({"dataset", exr.string(), "-o", out.string(), "-l", "CryptoObject", "--overwrite", "-q"}).exit_code, 0);
    EXPECT_FALSE(fs::exists(out / "soft" / "shot.exr"));
    EXPECT_FALSE(read_json(out / "instances.json")["annotations"][0].contains("soft_mask"));
    // A merge cannot make soft masks the shards lack.
    const CommandResult merge = cli({"dataset", "merge", out.string(), "-o", (dir / "m").string(), "--formats", "soft"});
    EXPECT_EQ(merge.exit_code, 1);
    EXPECT_EQ(merge.err, "cryptomatte: error: " + out.string() +
                             ": frame shot has no soft masks: they are made with the records (dataset --formats soft), "
                             "never by a merge\n");
}

namespace {

// The sRGB encoding (IEC 61966-2-1), written here apart from core's.
double srgb(double v) { return v <= 0.0031308 ? 12.92 * std::max(v, 0.0) : 1.055 * std::pow(v, 1 / 2.4) - 0.055; }

}  // namespace

TEST(CliDataset, ImagesAreTheBeautyThroughTheViewAs8BitPngs) {
    unsetenv("OCIO");  // the shipped config, whatever the machine's
    TempDir dir;
    const std::string frames = (dir / "shot.####.exr").string();
    render(kScenes / "assets.json", dir / "shot.0001.exr", {"--resolution", "64x36"});
    render(kScenes / "motion.json", dir / "shot.0002.exr", {"--resolution", "64x36"});
    const fs::path out = dir / "ds";
    const CommandResult r = cli({"dataset", frames, "-o", out.string(), "-l", "CryptoObject", "--formats",
                                 "coco,labels,panoptic,soft", "--image", "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const fs::path raw = dir / "raw";
    ASSERT_EQ(cli({"dataset", frames, "-o", raw.string(), "-l", "CryptoObject", "--image", "--view", "Raw", "-q"})
                  .exit_code, 0);
    for (int f = 1; f <= 2; ++f) {
        const std::string name = fmt::format("shot.{:04d}", f);
        SCOPED_TRACE(name);
        const FloatImage beauty = read_image(dir / (name + ".exr"));
        const FloatImage png = read_image(out / "images" / (name + ".png"));
        const FloatImage linear = read_image(raw / "images" / (name + ".png"));
        ASSERT_EQ(png.channels, (std::vector<std::string>{"R", "G", "B"}));
        ASSERT_EQ(png.window, beauty.display_window);
        std::size_t wrong = 0, wrong_raw = 0;
        for (int c = 0; c < 3; ++c)
            for (int y = 0; y < 36; ++y)
                for (int x = 0; x < 64; ++x) {
                    const double v = beauty.at(x, y, *beauty.find_channel(std::string(1, "RGB"[c])));
                    const double expected = std::lround(std::clamp(srgb(v), 0.0, 1.0) * 255) / 255.0;
                    const double expected_raw = std::lround(std::clamp(v, 0.0, 1.0) * 255) / 255.0;
                    // 8 bits: the value and its neighbour code either side of a rounding edge.
                    wrong += std::abs(png.at(x, y, std::size_t(c)) - expected) > 1.01 / 255;
                    wrong_raw += std::abs(linear.at(x, y, std::size_t(c)) - expected_raw) > 1.01 / 255;
                }
        EXPECT_EQ(wrong, 0u);
        EXPECT_EQ(wrong_raw, 0u);
    }
    // COCO's file_name is the image's, under images/.
    const json coco = read_json(out / "instances.json");
    EXPECT_EQ(coco["images"][0]["file_name"], "shot.0001.png");
    EXPECT_TRUE(fs::is_regular_file(out / "images" / "shot.0001.png"));

    // A layer the frame lacks is a bad frame, and the rest go on; a view the config lacks, before any work.
    const CommandResult nope = cli({"dataset", (dir / "shot.0001.exr").string(), "-o", (dir / "bad").string(), "-l",
                                    "CryptoObject", "--image", "diffuse", "-q"});
    EXPECT_EQ(nope.exit_code, 1);
    EXPECT_NE(nope.err.find((dir / "shot.0001.exr").string() + ": --image: no colour layer diffuse; its colour layers: "
                                                                "R, G, B"),
              std::string::npos)
        << nope.err;
    const CommandResult view = cli({"dataset", frames, "-o", (dir / "bad").string(), "--image", "--view", "Filmic"});
    EXPECT_EQ(view.exit_code, 2);
    EXPECT_NE(view.err.find("has no display / view sRGB / Filmic; it has sRGB / Standard, sRGB / Raw"), std::string::npos)
        << view.err;
    const CommandResult swallowed = cli({"dataset", "--image", frames, "-o", (dir / "bad").string()});
    EXPECT_EQ(swallowed.exit_code, 2);
    EXPECT_NE(swallowed.err.find("--image: '" + frames + "' is a render, not a colour layer: put --image after the "
                                 "renders, or write --image=LAYER"),
              std::string::npos)
        << swallowed.err;
    // A $OCIO that does not load is refused, never passed over for the shipped config.
    const std::string missing = (dir / "aces.ocio").string();
    setenv("OCIO", missing.c_str(), 1);
    const CommandResult ocio = cli({"dataset", frames, "-o", (dir / "bad").string(), "--image"});
    unsetenv("OCIO");
    EXPECT_EQ(ocio.exit_code, 2);
    EXPECT_NE(ocio.err.find("--image: " + missing + ": $OCIO: no such config"), std::string::npos) << ocio.err;
    const CommandResult alone = cli({"dataset", frames, "-o", (dir / "bad").string(), "--view", "Raw"});
    EXPECT_EQ(alone.exit_code, 2);
    EXPECT_NE(alone.err.find("--display and --view are for --image"), std::string::npos) << alone.err;
}
#endif

