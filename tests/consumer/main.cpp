// Uses the installed cryptomatte::core as a studio's tool would: prints the coverage sum of a
// matte list, then writes the matte as a 16-bit PNG (through the installed OpenImageIO plugin)
// and prints the sum read back from it. Through the one header that includes every installed
// header, so each compiles outside the source tree.
#include <cryptomatte/cryptomatte.h>

#include <cstdio>

int main(int argc, char** argv) {
    if (argc != 4) {
        std::fprintf(stderr, "usage: consumer FILE MATTE_LIST OUT.png\n");
        return 2;
    }
    try {
        const auto file = cryptomatte::CryptomatteFile::open(argv[1]);
        const auto& type = file.type("");
        const auto set = cryptomatte::MatteList::parse(argv[2]).resolve(type.manifest.get());
        const cryptomatte::FloatImage matte = cryptomatte::compute_matte(file, type, set);
        std::printf("%s %.4f\n", type.name().c_str(), matte.sum());
        cryptomatte::write_image(argv[3], matte);
        std::printf("png %.1f\n", cryptomatte::read_image(argv[3]).sum());
    } catch (const cryptomatte::Error& e) {
        std::fprintf(stderr, "consumer: error: %s\n", e.what());
        return 1;
    }
    return 0;
}
