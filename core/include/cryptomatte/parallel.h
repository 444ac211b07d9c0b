// The execution model (docs/architecture.md): one persistent pool of worker threads for the
// whole process, shared by core, the renderer, the viewer and batches. An operation takes a
// `threads` argument that limits how many threads it uses at once (0: every core); it never
// changes process-wide state, so calls from several threads at once (batch frames, the
// viewer's loader, Python with the GIL released) neither race nor slow each other down.
#pragma once

#include <functional>

namespace cryptomatte {

// The threads an operation may use: `threads` when it is above 0, else every core.
int thread_count(int threads = 0) noexcept;

// Runs body(from, to, slot) over [begin, end) cut into chunks of `grain` items (the last one
// may be shorter), on the shared pool, with at most thread_count(threads) chunks running at
// once, the calling thread among them. Chunks are taken in order as threads come free. `slot`
// lies in [0, thread_count(threads)) and no two chunks of one call run with the same slot at
// the same time, so it can index per-thread scratch. Blocks until every chunk has run; the
// first exception a chunk throws is rethrown here, and no chunk starts after it. Calls may
// nest (a chunk may call parallel_chunks again) and never deadlock: a caller runs its own
// chunks when the pool is busy.
void parallel_chunks(int begin, int end, int grain, int threads,
                     const std::function<void(int from, int to, int slot)>& body);

// Rows and other even work: [begin, end) in one contiguous range per thread, each at least
// `min_per_thread` items; a range too small to split runs inline on the calling thread, so a
// one-row pick never pays for a hand-off.
template <typename Body>
void parallel_for(int begin, int end, int threads, Body&& body, int min_per_thread = 16) {
    const int count = end - begin;
    if (count <= 0) return;
    int workers = count / (min_per_thread > 0 ? min_per_thread : 1);
    workers = workers < 1 ? 1 : workers;
    if (workers > thread_count(threads)) workers = thread_count(threads);
    if (workers == 1) return body(begin, end);
    const int grain = (count + workers - 1) / workers;
    parallel_chunks(begin, end, grain, workers, [&body](int from, int to, int) { body(from, to); });
}

// Sets the size of OpenEXR's own thread pool (compression and the reader core falls back to),
// once per process: the first call wins and later ones do nothing. For hosts, at start-up;
// core never calls it, and its own chunk decoder does not need it. 0: every core.
void init_openexr_threads(int threads = 0);

}  // namespace cryptomatte
