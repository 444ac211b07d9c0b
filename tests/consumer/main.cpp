// Prints the coverage sum of a matte list, through the installed cryptomatte::core.
#include <cryptomatte/file.h>
#include <cryptomatte/matte.h>
#include <cryptomatte/matte_list.h>

#include <cstdio>

int main(int argc, char** argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: consumer FILE MATTE_LIST\n");
        return 2;
    }
    try {
        const auto file = cryptomatte::CryptomatteFile::open(argv[1]);
        const auto& type = file.type("");
        const auto set = cryptomatte::MatteList::parse(argv[2]).resolve(type.manifest.get());
        std::printf("%s %.4f\n", type.name().c_str(), cryptomatte::compute_matte(file, type, set).sum());
    } catch (const cryptomatte::Error& e) {
        std::fprintf(stderr, "consumer: error: %s\n", e.what());
        return 1;
    }
    return 0;
}
