// Small vector vocabulary of the engine: Eigen's fixed 3-vector.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

namespace talus {

using Vec3 = Eigen::Vector3d;

}  // namespace talus
