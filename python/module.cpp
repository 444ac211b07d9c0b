// The `cryptomatte` Python module: open Cryptomatte EXRs, list their types and manifests,
// parse and format matte lists, extract mattes as numpy arrays, pick at a pixel, and run the
// Keyer, Decryptomatte, Encryptomatte and Preview nodes. Everything is computed by
// cryptomatte::core; errors are cryptomatte.Error with the CLI's message.
#include "bindings.h"

#include <cryptomatte/parallel.h>

PYBIND11_MODULE(cryptomatte, m) {
    namespace cp = cryptomatte::python;
    cryptomatte::init_openexr_threads();  // OpenEXR's own pool, once, for every core
    m.doc() =
        "Cryptomatte toolkit: read Cryptomatte EXRs, extract mattes as numpy arrays, pick, and "
        "run the Keyer, Decryptomatte, Encryptomatte and Preview nodes.\n\n"
        "    import cryptomatte\n"
        "    f = cryptomatte.open(\"shot.1001.exr\")\n"
        "    m = f.matte(\"CryptoObject\", \"bunny*\")   # float32 (height, width)\n\n"
        "Failures raise cryptomatte.Error (a RuntimeError) whose text is the one the CLI prints "
        "after 'cryptomatte: error: '.";
    m.attr("__version__") = CRYPTOMATTE_VERSION;
    cp::bind_errors(m);
    cp::bind_ids(m);
    cp::bind_selection(m);
    cp::bind_file(m);
    cp::bind_frame(m);
    cp::bind_nodes(m);
    cp::bind_diff(m);
    cp::bind_rewrite(m);
    cp::bind_dataset(m);
}
