// Writing a segmentation dataset (docs/dataset.md). Each frame's annotations are kept as a
// record of its own, DIR/cryptomatte-frames/NAME.json, written whole or not at all, so that frames run in
// any order and on any machine, an interrupted run resumes, and memory stays flat however many
// frames there are. assemble_dataset then reads the records one at a time into the formats:
//   - coco:   DIR/instances.json, COCO's instances (compressed RLE, or counts);
//   - labels: DIR/labels/NAME.instances.png and NAME.categories.png (16-bit indices, 0 for
//             unlabelled) and DIR/labels.json, the index of every instance and category.
// Instance and category indices, image and annotation ids depend only on the records
// assembled, never on the order the frames ran in.
#pragma once

#include <cryptomatte/dataset.h>

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace cryptomatte {

// One frame's annotations, and what they were made from.
struct FrameRecord {
    std::size_t image_id = 0;  // 1 + the frame's place among the renders of the run that made it
    std::string name;          // names the frame's files: the render's file name without .exr
    std::string render;        // the render's path
    std::optional<int> frame;  // its frame number, for a sequence
    // What the annotations depend on besides the render (the type, the selection, the
    // categories, the least area), as the host words it: a record made otherwise is not
    // resumed from.
    std::string settings;
    std::vector<std::string> categories;  // those known before any frame (DatasetSpec::categories)
    FrameAnnotations annotations;
};

// DIR/cryptomatte-frames/NAME.json.
std::filesystem::path frame_record_path(const std::filesystem::path& dir, std::string_view name);
// Written whole or not at all, making the folders.
void write_frame_record(const std::filesystem::path& dir, const FrameRecord& record);
// A record that is not one (unreadable, broken, of an unknown version, or named otherwise than
// its file) is an Error naming it.
FrameRecord read_frame_record(const std::filesystem::path& path);

struct DatasetFormats {
    bool coco = true;
    bool labels = false;
};

struct DatasetSpec {
    DatasetFormats formats;
    // The categories known before any frame, in id order (CategoryMap::declared()); those the
    // records add come after, sorted.
    std::vector<std::string> categories;
    bool rle_counts = false;  // COCO segmentations as uncompressed counts, not strings
};

struct DatasetSummary {
    std::size_t images = 0;
    std::size_t annotations = 0;
    std::size_t instances = 0;           // distinct (ID, name) over every frame
    std::vector<std::string> categories;  // in id order, from 1
    std::size_t uncategorised = 0;       // over every frame, as the records say
    std::size_t too_small = 0;
    std::vector<std::filesystem::path> written;  // every file, in the order written
};

// A frame of the dataset: its image id (1 + its place among the renders asked for) and name.
struct DatasetImage {
    std::size_t id = 0;
    std::string name;
};

// Writes the formats from the records of `images` (each must exist), every file a temporary
// until all are whole, then renamed into place together; then removes the dataset's files that
// are no longer part of it (other frames' records and labels, formats not asked for). More
// than 65,535 instances or categories cannot be 16-bit labels: an Error before anything is
// written.
DatasetSummary assemble_dataset(const std::filesystem::path& dir, const std::vector<DatasetImage>& images,
                                const DatasetSpec& spec, int threads = 0);

// Every record in a dataset's folder, by name (its file's), in name order.
std::vector<std::string> frame_record_names(const std::filesystem::path& dir);

// Joins the datasets that shards of one run wrote (each a share of the frames, with ids from
// the whole list) into `dir`: their records, which must have been made with the same settings
// and be of different frames, are copied in, and the files assembled from all of them, as one
// run over every frame would assemble them. `spec.categories` is taken from the records.
DatasetSummary merge_datasets(const std::vector<std::filesystem::path>& shards, const std::filesystem::path& dir,
                              DatasetSpec spec, int threads = 0);

// Whether `dir` holds any of a dataset's files: records, instances.json, labels.json, label images.
bool holds_dataset(const std::filesystem::path& dir);

}  // namespace cryptomatte
