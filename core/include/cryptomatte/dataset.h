// Segmentation annotations from a Cryptomatte type, for machine-learning datasets
// (docs/dataset.md): every name that wins a pixel is an instance, with its hard mask (the
// pixels it dominates, as labels.h decides), its area, box and COCO RLE, and its category.
#pragma once

#include <cryptomatte/coco_rle.h>
#include <cryptomatte/error.h>
#include <cryptomatte/file.h>
#include <cryptomatte/id.h>
#include <cryptomatte/image.h>
#include <cryptomatte/manifest.h>
#include <cryptomatte/matte_list.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace cryptomatte {

// The category without a map: every name is an "object".
inline constexpr const char* kDefaultCategory = "object";

// Which category each name is in.
class CategoryMap {
public:
    // Every name in kDefaultCategory.
    CategoryMap() = default;
    // Entries in order, each a matte list (docs/matte-list.md: names, wildcards, exclusions,
    // <IDs>) and its category. The first entry whose list selects a name gives its category;
    // a name no entry selects has none. A bad matte list or an empty category is an Error
    // (code "bad-categories") naming `where`.
    static CategoryMap from_entries(const std::vector<std::pair<std::string, std::string>>& entries,
                                    const Location& where = {});
    // A JSON object of matte lists to categories, {"tree*": "vegetation", ...}, in the file's
    // order. An unreadable file, JSON that is not such an object, or a bad entry is an Error
    // (code "bad-categories") naming the file.
    static CategoryMap read_json(const std::filesystem::path& path);
    // The part of each name before its last ':' or '/' ("rocks" for "rocks:rock_12",
    // "/garden/flowers" for "/garden/flowers/flower_3"); a name with neither is an "object".
    static CategoryMap by_namespace();

    // The category of each (ID, name) of one frame, or nothing for a name no entry selects.
    // `manifest` resolves the entries' names and wildcards, as for a selection.
    std::vector<std::optional<std::string>> categorise(const std::vector<std::pair<Id, std::string>>& instances,
                                                       const Manifest* manifest) const;
    // The categories the entries name, in the order first named; for the other two kinds,
    // kDefaultCategory alone and nothing (the names say).
    std::vector<std::string> declared() const;

private:
    enum class Kind { One, Entries, Namespace };
    Kind kind_ = Kind::One;
    std::vector<std::pair<MatteList, std::string>> entries_;
};

// One instance of a frame.
struct DatasetInstance {
    Id id = kBackgroundId;
    std::string name;      // its first manifest name, else its ID as 8 hex digits
    std::string category;
    CocoRle mask;          // the pixels it dominates, over the display window
    double coverage = 0;   // its coverage summed over those pixels
    // Where it has any coverage, in display coordinates: its soft mask's box. Found only when
    // soft masks are made (DatasetAnnotator::write_frame_files); empty otherwise.
    Box coverage_box;
};

struct FrameAnnotations {
    Box display;    // the display window: the image COCO describes
    int width = 0;  // of the display window
    int height = 0;
    std::vector<DatasetInstance> instances;  // in ascending ID order
    std::size_t uncategorised = 0;           // instances no category entry selects: left out
    std::size_t too_small = 0;               // instances of fewer pixels than min_area: left out
};

struct AnnotateOptions {
    const IdSet* selected = nullptr;           // the IDs that may be instances (nullptr: every ID)
    const CategoryMap* categories = nullptr;   // nullptr: every name in kDefaultCategory
    std::uint64_t min_area = 1;                // fewer pixels and an instance is left out
};

// The instances of one frame's type. Selected IDs still compete with the rest: a pixel another
// object dominates is not given to the selected ID beneath it (labels.h). Pure: the same
// file gives the same annotations, whatever the thread count.
FrameAnnotations annotate_frame(const CryptomatteFile& file, const CryptomatteType& type,
                                const AnnotateOptions& options = {}, int threads = 0);

}  // namespace cryptomatte
