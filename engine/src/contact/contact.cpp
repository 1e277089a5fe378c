// Per-contact state (contact.h): its strain energy and release.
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
  work_s = k.ks > 0 ? 0.5 * fs.squaredNorm() / k.ks : 0;
  work_b = k.kb > 0 ? 0.5 * mb.squaredNorm() / k.kb : 0;
  work_t = k.kt > 0 ? 0.5 * mt * mt / k.kt : 0;
  state = (work_s + work_b + work_t > 0) ? kReleased : 0;
  fs.setZero();
  mb.setZero();
  mt = 0;
  un = 0;
}

}  // namespace talus
