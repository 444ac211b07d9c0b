// Dataset annotations (cryptomatte/dataset.h): categories from matte lists, namespaces or
// one default; and each frame's instances, whose COCO runs a decoder written here turns back
// into exactly the pixels compute_labels gives each ID.
#include "support/coco_mask.h"
#include "support/fixtures.h"
#include "support/ranked_sample.h"
#include "support/synthetic_exr.h"

#include <cryptomatte/dataset.h>
#include <cryptomatte/file.h>
#include <cryptomatte/labels.h>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <fstream>

using namespace cryptomatte;
using namespace cryptomatte::test;
namespace fs = std::filesystem;

namespace {

std::vector<std::optional<std::string>> categories_of(const CategoryMap& map, const std::vector<std::string>& names) {
    Manifest manifest;
    std::vector<std::pair<Id, std::string>> instances;
    for (const std::string& name : names) {
        manifest.add(name, id_from_name(name));
        instances.emplace_back(id_from_name(name), name);
    }
    return map.categorise(instances, &manifest);
}

std::string error_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        EXPECT_EQ(e.code(), "bad-categories") << e.what();
        return e.what();
    }
    return "no error";
}

// Every instance's runs, decoded here, are exactly the pixels compute_labels gives its ID, and
// every ID that wins a pixel is an instance.
void expect_instances_match_labels(const CryptomatteFile& file, const CryptomatteType& type) {
    const FrameAnnotations frame = annotate_frame(file, type);
    const LabelMap labels = compute_labels(file, type);
    ASSERT_EQ(frame.width, labels.window.width());
    ASSERT_EQ(frame.height, labels.window.height());
    ASSERT_EQ(frame.instances.size(), labels.table.size());
    for (std::size_t k = 0; k < labels.table.size(); ++k) {
        const DatasetInstance& instance = frame.instances[k];
        SCOPED_TRACE(instance.name);
        EXPECT_EQ(instance.id, labels.table[k].id);
        EXPECT_EQ(instance.category, "object");
        EXPECT_EQ(instance.mask.area(), labels.table[k].pixels);
        EXPECT_DOUBLE_EQ(instance.coverage, labels.table[k].coverage);
        const std::vector<std::uint8_t> mask = decode_coco_mask(instance.mask.counts, frame.width, frame.height);
        std::size_t wrong = 0;
        for (int y = 0; y < frame.height; ++y)
            for (int x = 0; x < frame.width; ++x)
                wrong += mask[std::size_t(y) * frame.width + x] !=
                         (labels.at(x + labels.window.xmin, y + labels.window.ymin) == k + 1 ? 1 : 0);
        EXPECT_EQ(wrong, 0u);
        if (type.manifest && !type.manifest->names_for(instance.id).empty())
            EXPECT_EQ(instance.name, type.manifest->names_for(instance.id).front());
    }
}

}  // namespace

TEST(CategoryMap, TheFirstEntryThatSelectsANameWinsAndTheRestAreLeftOut) {
    const CategoryMap map = CategoryMap::from_entries(
        {{"rock_*, -rock_2", "stone"}, {"rock_2", "special"}, {"tree*", "vegetation"}, {"bush", "vegetation"}});
    EXPECT_EQ(categories_of(map, {"rock_1", "rock_2", "tree_a", "bush", "car"}),
              (std::vector<std::optional<std::string>>{"stone", "special", "vegetation", "vegetation", std::nullopt}));
    EXPECT_EQ(map.declared(), (std::vector<std::string>{"stone", "special", "vegetation"}));
}

TEST(CategoryMap, NamespacesAndTheDefault) {
    EXPECT_EQ(categories_of(CategoryMap::by_namespace(),
                            {"rocks:rock_12", "/garden/flowers/flower_3", "/obj/instance1:instances:12", "bunny", "/top"}),
              (std::vector<std::optional<std::string>>{"rocks", "/garden/flowers", "/obj/instance1:instances", "object",
                                                       "object"}));
    EXPECT_TRUE(CategoryMap::by_namespace().declared().empty());
    EXPECT_EQ(categories_of(CategoryMap(), {"a", "b"}), (std::vector<std::optional<std::string>>{"object", "object"}));
    EXPECT_EQ(CategoryMap().declared(), (std::vector<std::string>{"object"}));
}

TEST(CategoryMap, JsonKeepsTheFilesOrderAndBadMapsSayWhy) {
    TempDir dir;
    const auto write = [&](const std::string& name, const std::string& text) {
        std::ofstream(dir / name) << text;
        return dir / name;
    };
    // "*" last: were the keys sorted, it would come first and take every name.
    const CategoryMap map = CategoryMap::read_json(write("map.json", R"({"tree*": "vegetation", "*": "other"})"));
    EXPECT_EQ(categories_of(map, {"tree_1", "car"}), (std::vector<std::optional<std::string>>{"vegetation", "other"}));

    const fs::path missing = dir / "missing.json";
    EXPECT_EQ(error_of([&] { CategoryMap::read_json(missing); }), missing.string() + ": categories: cannot be read");
    const fs::path array = write("array.json", R"(["tree*"])");
    EXPECT_EQ(error_of([&] { CategoryMap::read_json(array); }),
              array.string() + ": categories: expected an object of matte lists to categories, {\"tree*\": \"vegetation\"}");
    const fs::path number = write("number.json", R"({"tree*": 3})");
    EXPECT_EQ(error_of([&] { CategoryMap::read_json(number); }),
              number.string() + ": categories: \"tree*\": the category is number, not a string");
    const fs::path empty = write("empty.json", R"({"tree*": ""})");
    EXPECT_EQ(error_of([&] { CategoryMap::read_json(empty); }), empty.string() + ": categories: \"tree*\": the category is empty");
    const fs::path quote = write("quote.json", R"({"\"tree": "vegetation"})");
    EXPECT_EQ(error_of([&] { CategoryMap::read_json(quote); }),
              quote.string() + ": categories: \"\"tree\": matte list: unterminated quote at column 1");
    const fs::path broken = write("broken.json", R"({"tree*": )");
    EXPECT_NE(error_of([&] { CategoryMap::read_json(broken); }).find(broken.string() + ": categories: not JSON ("),
              std::string::npos);
}

TEST(AnnotateFrame, HandMadeRanks) {
    TempDir dir;
    const CryptomatteFile file = CryptomatteFile::open(write_ranked_sample(dir));
    const CryptomatteType& type = file.type("CryptoObject");
    const FrameAnnotations frame = annotate_frame(file, type);
    EXPECT_EQ(frame.width, 8);
    EXPECT_EQ(frame.height, 6);
    // c holds x < 4 of row 4, whole: 4 pixels, its box [0, 4, 4, 1], down four columns.
    const auto c = std::find_if(frame.instances.begin(), frame.instances.end(),
                                [](const DatasetInstance& i) { return i.name == "c"; });
    ASSERT_NE(c, frame.instances.end());
    EXPECT_EQ(c->id, kC);
    EXPECT_EQ(c->mask.area(), 4u);
    EXPECT_EQ(c->mask.bbox(), (std::array<std::uint32_t, 4>{0, 4, 4, 1}));
    EXPECT_EQ(c->mask.counts, (std::vector<std::uint32_t>{4, 1, 5, 1, 5, 1, 5, 1, 25}));
    EXPECT_DOUBLE_EQ(c->coverage, 4.0);
    // b holds row 0 (0.6 over two ranks, against a's 0.4), and row 1 only if it is the smaller ID.
    const auto b = std::find_if(frame.instances.begin(), frame.instances.end(),
                                [](const DatasetInstance& i) { return i.name == "b"; });
    ASSERT_NE(b, frame.instances.end());
    EXPECT_EQ(b->mask.area(), kB < kA ? 16u : 8u);
    expect_instances_match_labels(file, type);

    // At least 5 pixels: c's 4 are left out, and said.
    AnnotateOptions options;
    options.min_area = 5;
    const FrameAnnotations big = annotate_frame(file, type, options);
    EXPECT_EQ(big.too_small, 1u);
    EXPECT_TRUE(std::none_of(big.instances.begin(), big.instances.end(),
                             [](const DatasetInstance& i) { return i.name == "c"; }));
    // A category map that names only c leaves the others out, and counts them.
    const CategoryMap only_c = CategoryMap::from_entries({{"c", "thing"}});
    options = {};
    options.categories = &only_c;
    const FrameAnnotations things = annotate_frame(file, type, options);
    ASSERT_EQ(things.instances.size(), 1u);
    EXPECT_EQ(things.instances[0].category, "thing");
    EXPECT_EQ(things.uncategorised, frame.instances.size() - 1);
}

TEST(AnnotateFrame, EverySamplesInstancesDecodeToTheirLabelPixels) {
    for (const std::string& path : {kCornell, kSpecial, kMulti, kSidecar}) {
        const CryptomatteFile file = CryptomatteFile::open(path);
        for (const CryptomatteType& type : file.types()) {
            SCOPED_TRACE(path + " " + type.name());
            expect_instances_match_labels(file, type);
        }
    }
}
