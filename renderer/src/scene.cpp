#include <cryptomatte/render/scene.h>

namespace cryptomatte::render {

std::vector<CryptoType> standard_types() {
    return {{"CryptoObject", NameRule::Object},
            {"CryptoAsset", NameRule::Asset},
            {"CryptoMaterial", NameRule::Material}};
}

Box Scene::data_window() const { return render.crop ? *render.crop : display_window(); }

}  // namespace cryptomatte::render
