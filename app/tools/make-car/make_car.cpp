// anicoat-make-car: writes the project's car (makeCarBody, core/src/geometry/car_model.cpp) as
// models/car.gltf + .bin. Run and commit the files whenever car_model.cpp changes:
// `anicoat-make-car models/car.gltf`.
#include <iostream>

#include "anicoat/core/util/error.h"
#include "anicoat/core/geometry/mesh.h"

int main(int argc, char** argv) {
    if (argc != 2) {
        std::cerr << "usage: anicoat-make-car OUT.gltf\n";
        return 1;
    }
    try {
        const anicoat::Mesh car = anicoat::makeCarBody();
        anicoat::saveGltf(car, argv[1]);
        std::cout << argv[1] << ": " << car.vertexCount() << " vertices, " << car.triangleCount() << " triangles\n";
        for (const auto& p : car.parts) std::cout << "  " << p.name << ": " << p.indexCount / 3 << " triangles\n";
    } catch (const anicoat::Error& e) {
        std::cerr << "anicoat-make-car: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
