#include "anicoat/core/framework/baselines.h"

#include <string>

#include "anicoat/core/framework/averaging.h"
#include "anicoat/core/framework/characteristic.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/util/parallel.h"

namespace anicoat {

namespace {

FullSet replicate(const AngularGrid& g, const std::vector<const Image*>& subspace) {
    FullSet out;
    out.images.resize(g.nTheta_h() * g.nTheta_d() * g.nPhi_h());
    parallelFor(
        out.images.size(),
        [&](std::size_t cell) {
            out.images[cell] = *subspace[cell / g.nPhi_h()];  // cell / nφh = charIndex(ih, id)
        },
        8);
    return out;
}

}  // namespace

FullSet isotropicBaseline(const Coating& coating) {
    characteristicBrdf(coating);  // checks presence and size
    std::vector<const Image*> sub;
    for (const Image& im : coating.characteristic->images) sub.push_back(&im);
    return replicate(coating.grid, sub);
}

std::size_t referenceIsotropicIndex(const Coating& coating) {
    // Filip et al. 2021, Sec. 8.1: the θh × θd subspace closest to the mean subspace over all φh.
    return characteristicSubspaceIndex(coating.grid, fullBrdf(coating));
}

FullSet referenceIsotropicBaseline(const Coating& coating) {
    const std::size_t ip = referenceIsotropicIndex(coating);
    const AngularGrid& g = coating.grid;
    std::vector<const Image*> sub;
    for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih)
        for (std::size_t id = 0; id < g.nTheta_d(); ++id) sub.push_back(&coating.full->images[g.fullIndex(ih, id, ip)]);
    return replicate(g, sub);
}

std::vector<float> weightingScale(const AngularGrid& g, const std::vector<double>& bc, const std::vector<double>& b) {
    ANICOAT_CHECK(bc.size() == g.nTheta_h() * g.nTheta_d() && b.size() == bc.size() * g.nPhi_h(),
                  "weightingScale: B_C or B disagrees with the grid");
    std::vector<float> scale(b.size(), 0.0f);
    for (std::size_t cell = 0; cell < b.size(); ++cell) {
        const double c = bc[cell / g.nPhi_h()];  // fullIndex / nφh = charIndex
        // Filip et al. 2021, Sec. 6, step 3 applied to texels (Fig. 12 right): S_C · B / B_C.
        scale[cell] = c > 0.0 ? static_cast<float>(b[cell] / c) : 0.0f;
    }
    return scale;
}

FullSet weightingBaseline(const Coating& coating, const std::vector<double>& b) {
    const std::vector<double> bc = characteristicBrdf(coating);
    const AngularGrid& g = coating.grid;
    checkBrdfValues(b, g.nTheta_h() * g.nTheta_d() * g.nPhi_h(), "composed BRDF B");
    const std::vector<float> scale = weightingScale(g, bc, b);
    FullSet out;
    out.images.resize(b.size());
    parallelFor(
        b.size(),
        [&](std::size_t cell) {
            const Image& src = coating.characteristic->images[cell / g.nPhi_h()];
            const float w = scale[cell];
            Image dst(src.width(), src.height(), src.channels());
            const std::size_t n = src.values().size();
            for (std::size_t k = 0; k < n; ++k) dst.data()[k] = w * src.data()[k];
            out.images[cell] = std::move(dst);
        },
        8);
    return out;
}

}  // namespace anicoat
