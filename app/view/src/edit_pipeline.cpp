#include "anicoat/view/edit_pipeline.h"

#include "anicoat/core/framework/averaging.h"
#include "anicoat/core/framework/composition.h"
#include "anicoat/core/util/error.h"

namespace anicoat {

AnisoModelParams initialParams(const Coating& coating) {
    AnisoModelParams p;
    if (coating.anisotropic && !coating.anisotropic->values.empty())
        p.rhoRef = defaultRhoRef(coating.anisotropic->values);
    return p;
}

}  // namespace anicoat
