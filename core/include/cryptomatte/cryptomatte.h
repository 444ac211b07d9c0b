// cryptomatte::core: reading Cryptomatte EXRs, resolving selections through their manifests and
// summing coverage into mattes; writing mattes and Cryptomatte files. Every public header, and
// the rules they all keep, stated here once (docs/architecture.md lists each header's concept).
//
// Errors. A function that fails throws cryptomatte::Error (error.h), complete where it is made:
// the file, the Cryptomatte type and the reason, as far as they are known, and a stable code for
// pipelines. Hosts print Error::what() as one line, "FILE: TYPE: reason", and may add their own
// way out of Error::hint() (the CLI names its -l flag; core's reasons name no host's flags).
// Something recoverable is a Warning, collected into a Warnings list the caller passes, never
// printed by the library. Nothing is patched afterwards; a re-wrapped error keeps its code.
//
// Pixels and regions. Coordinates are display coordinates, y growing downwards, as EXR stores
// them (pick.h converts Nuke's bottom-up rows). A Box is inclusive. An operation over pixels
// takes `const std::optional<Box>& region`: by default the display window; pixels the file does
// not hold (outside the data window) are 0 coverage, ID 0. Results are images over the region.
//
// Threads. An operation that can run in parallel takes `int threads` last: the most threads it
// uses at once, 0 meaning every core. It runs on the one process-wide pool (parallel.h) and never
// changes process-wide state, so calls from several threads at once neither race nor slow each
// other down. Results are the same whatever the thread count (sums of floats may differ in their
// last digits where documented).
//
// Ownership. Results are values (FloatImage, RankImage, reports), moved out. A CryptomatteFile
// owns its headers, manifests and the one OpenEXRCore context its readers share; the types it
// hands out (CryptomatteType&) live as long as it does, and readers that take a file and a type
// must not outlive either. Decoded ranks and manifests travel between nodes as shared read-only
// objects (LoadedType), so copying a Frame is cheap.
//
// Outputs. Every writer writes a temporary file beside its target and renames it into place, so
// an output appears whole or not at all, even when the process is interrupted; no writer ever
// overwrites the files it read (WriteOptions::inputs). Formats and paths are checked before any
// pixel is computed.
//
// Names are UTF-8 bytes; IDs are compared bit for bit, never as floats (id.h).
#pragma once

#include <cryptomatte/accelerators.h>
#include <cryptomatte/coco_rle.h>
#include <cryptomatte/coverage_stats.h>
#include <cryptomatte/dataset.h>
#include <cryptomatte/dataset_writer.h>
#include <cryptomatte/diff.h>
#include <cryptomatte/error.h>
#include <cryptomatte/extract.h>
#include <cryptomatte/file.h>
#include <cryptomatte/frame.h>
#include <cryptomatte/id.h>
#include <cryptomatte/image.h>
#include <cryptomatte/image_io.h>
#include <cryptomatte/labels.h>
#include <cryptomatte/lint.h>
#include <cryptomatte/manifest.h>
#include <cryptomatte/manifest_tree.h>
#include <cryptomatte/matte.h>
#include <cryptomatte/matte_list.h>
#include <cryptomatte/merge.h>
#include <cryptomatte/node.h>
#include <cryptomatte/nodes/decryptomatte.h>
#include <cryptomatte/nodes/encryptomatte.h>
#include <cryptomatte/nodes/keyer.h>
#include <cryptomatte/nodes/preview_node.h>
#include <cryptomatte/parallel.h>
#include <cryptomatte/pick.h>
#include <cryptomatte/rank_image.h>
#include <cryptomatte/repack.h>
#include <cryptomatte/rewrite.h>
#include <cryptomatte/sequence.h>
#include <cryptomatte/writer.h>
