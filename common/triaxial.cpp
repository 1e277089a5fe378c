// The triaxial test's result vocabulary (triaxial.h).
#include "triaxial.h"

namespace talus::common::triaxial {

const std::vector<std::string>& series_columns() {
  static const std::vector<std::string> columns = {kTime,    kAxialStrain,  kDeviatoric,     kVolumetricStrain, kSigma1,
                                                   kSigma3, kCoordination, kInertialNumber, kPorosity};
  return columns;
}

}  // namespace talus::common::triaxial
