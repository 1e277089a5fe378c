#include "contact/contact.h"

namespace talus {

double Contact::strain_energy() const {
  if (!touching()) return 0;
  double e = fn() * un;  // F_n^2 / k_n
  if (k.ks > 0) e += fs.squaredNorm() / k.ks;
  if (k.kb > 0) e += mb.squaredNorm() / k.kb;
  if (k.kt > 0) e += mt * mt / k.kt;
  return 0.5 * e;
}

void Contact::release() {
  state = 0;
  fs.setZero();
  mb.setZero();
  mt = 0;
  un = 0;
  work_s = work_b = work_t = 0;
}

}  // namespace talus
