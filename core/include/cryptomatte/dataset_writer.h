// Writing a segmentation dataset (docs/dataset.md). Each frame's annotations are kept as a
// record of its own, DIR/cryptomatte-frames/NAME.json, written whole or not at all, so that frames run in
// any order and on any machine, an interrupted run resumes, and memory stays flat however many
// frames there are. assemble_dataset then reads the records one at a time into the formats:
//   - coco:   DIR/instances.json, COCO's instances (compressed RLE, or counts);
//   - labels: DIR/labels/NAME.instances.png and NAME.categories.png (16-bit indices, 0 for
//             unlabelled) and DIR/labels.json, the index of every instance and category;
//   - panoptic: DIR/panoptic/NAME.png (8-bit RGB, segment id R + 256·G + 256²·B, 0 unlabelled)
//             and DIR/panoptic.json, COCO's panoptic segments_info.
// Soft masks (DIR/soft/NAME.exr, one part per instance, or DIR/soft/NAME/ID.png) and images
// (DIR/images/NAME.png) come from the render itself, so they are written with the frame's
// record, before it: a record on disk means its frame's files are whole.
// Instance and category indices, image and annotation ids depend only on the records
// assembled, never on the order the frames ran in.
#pragma once

#include <cryptomatte/dataset.h>
#include <cryptomatte/display_transform.h>
#include <cryptomatte/file.h>
#include <cryptomatte/matte_list.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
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
    std::string render_stamp;  // its size and modification time when annotated (render_stamp())
    std::optional<int> frame;  // its frame number, for a sequence
    // What the annotations depend on besides the render (the type, the selection, the
    // categories, the least area), as the host words it: a record made otherwise is not
    // resumed from.
    std::string settings;
    std::vector<std::string> categories;  // those known before any frame (DatasetSpec::categories)
    // The run's whole list of frames: how many, and a fingerprint of their names in order. Shards
    // of one run agree on both, and a merge needs every image id from 1 to `frames`.
    std::size_t frames = 0;
    std::string frame_list;
    FrameAnnotations annotations;
    // What was written with the record (DatasetAnnotator::write_frame_files): the soft masks'
    // format ("exr", "png", or "" for none), and whether DIR/images/NAME.png was.
    std::string soft;
    bool image = false;
};

// How soft masks are written: float EXR, one part per instance over its box (the cropped
// layout of `extract --layout parts`), or a 16-bit PNG per instance, cropped the same.
enum class SoftMaskFormat { Exr, Png };

// What a dataset's frames are annotated with, as a host asks for it.
struct DatasetRequest {
    std::string type;                 // empty: the file's only type
    std::string select;               // a matte list of the names that may be instances; empty: all
    std::filesystem::path categories;  // a category map (CategoryMap::read_json); empty: none
    bool categories_from_namespace = false;
    std::uint64_t min_area = 1;
    OpenOptions open;
    // Soft masks: each instance's coverage over its box.
    bool soft = false;
    SoftMaskFormat soft_format = SoftMaskFormat::Exr;
    // The frame as an 8-bit PNG through the OpenColorIO display/view transform: the colour
    // layer `image_layer` (a ColourLayer's label or name; empty: the beauty, find_beauty's).
    bool image = false;
    std::string image_layer;
    std::string display;  // empty: the config's default display, and its default view
    std::string view;
};

// Annotates frames into records, the one way every host does (the CLI, Python, a Dask worker):
// the request is read once, so a bad category map or selection is an Error before any frame.
class DatasetAnnotator {
public:
    explicit DatasetAnnotator(DatasetRequest request);

    // What every record it makes says it was made with: the request and the category map's
    // text. A record made otherwise is not resumed from, nor merged with.
    const std::string& settings() const noexcept { return settings_; }
    const std::vector<std::string>& declared_categories() const noexcept { return declared_; }
    const DatasetRequest& request() const noexcept { return request_; }

    // The record of one frame, `image_id` its place among the renders. The file's and the
    // type's warnings, and the selection's, go to `warnings`. Pure: nothing is written.
    FrameRecord annotate(const CryptomatteFile& file, std::size_t image_id, std::optional<int> frame,
                         Warnings* warnings, int threads = 0) const;
    FrameRecord annotate(const std::filesystem::path& render, std::size_t image_id, std::optional<int> frame = {},
                         Warnings* warnings = nullptr, int threads = 0) const;

    // Whether the request makes files of the frame's own (soft masks, an image).
    bool writes_frame_files() const noexcept { return request_.soft || request_.image; }
    // Writes the soft masks and the image the request asks for into `dir`, all of them whole or
    // none, and says so in `record` (its instances' coverage boxes, FrameRecord::soft, ::image).
    // A frame without the colour layer asked for is an Error naming it and the layers it has.
    void write_frame_files(const std::filesystem::path& dir, const CryptomatteFile& file, FrameRecord& record,
                           int threads = 0) const;

private:
    DatasetRequest request_;
    CategoryMap categories_;
    std::shared_ptr<const DisplayTransform> display_;
    std::optional<MatteList> selection_;
    std::string settings_;
    std::vector<std::string> declared_;
};

// "N bytes, modified T" of a render, so that a record of a file rendered again is not resumed
// from; empty when the file cannot be looked at (a file opened from memory).
std::string render_stamp(const std::filesystem::path& render);

// The name a render's files take in a dataset: its file name without ".exr".
std::string dataset_frame_name(const std::filesystem::path& render);
// The fingerprint of a run's frame names, in order (FrameRecord::frame_list).
std::string dataset_frame_list(const std::vector<std::string>& names);

// A record as its file holds it, and back (an Error naming `where` when it is not one).
std::string frame_record_json(const FrameRecord& record);
FrameRecord parse_frame_record(std::string_view text, const std::filesystem::path& where);

// DIR/cryptomatte-frames/NAME.json.
std::filesystem::path frame_record_path(const std::filesystem::path& dir, std::string_view name);
// Written whole or not at all, making the folders.
void write_frame_record(const std::filesystem::path& dir, const FrameRecord& record);
// The files a record says were written with it (soft masks, image), in `dir`: staged beside
// the record; the assembly publishes them as soft/NAME.exr, soft/NAME/ID.png and images/NAME.png
// (hard links, so the dataset before a run stays whole until the new one is in place).
std::vector<std::filesystem::path> frame_files(const std::filesystem::path& dir, const FrameRecord& record);
// A record that is not one (unreadable, broken, of an unknown version, or named otherwise than
// its file) is an Error naming it.
FrameRecord read_frame_record(const std::filesystem::path& path);

struct DatasetFormats {
    bool coco = true;
    bool labels = false;
    bool panoptic = false;
    bool soft = false;  // made with the records (DatasetRequest::soft), listed by instances.json
};

// "coco", "labels", "panoptic", "soft" or several, comma-separated; an Error (code
// "bad-formats") names the one that is not a format.
DatasetFormats parse_dataset_formats(std::string_view text);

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
// the whole list) into `dir`: their records, which must have been made with the same settings,
// of the same list of frames, be of different frames and together hold every one of them, are
// checked, then copied in, and the files assembled from all of them, as one run over every
// frame would assemble them; an Error before anything is written otherwise (naming the frames
// missing). `spec.categories` is taken from the records.
DatasetSummary merge_datasets(const std::vector<std::filesystem::path>& shards, const std::filesystem::path& dir,
                              DatasetSpec spec, int threads = 0);

// Whether `dir` holds any of a dataset's files: records, instances.json, labels.json, label images.
bool holds_dataset(const std::filesystem::path& dir);

}  // namespace cryptomatte
