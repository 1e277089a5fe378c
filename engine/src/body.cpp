// Bodies' arrays (body.h): adding a sphere, removing some.
#include "body.h"

#include <numbers>

namespace talus {

void Bodies::push(const Vec3& pos, double radius, double density, std::uint16_t mat, Kind k) {
  x.push_back(pos);
  v.push_back(Vec3::Zero());
  w.push_back(Vec3::Zero());
  f.push_back(Vec3::Zero());
  t.push_back(Vec3::Zero());
  r.push_back(0);
  m.push_back(0);
  inv_m.push_back(0);
  inv_i.push_back(0);
  set_radius(size() - 1, radius, density);
  material.push_back(mat);
  kind.push_back(k);
  motion.push_back(Motion::dynamic);
  dissipated.push_back({0, 0, 0});
}

void Bodies::set_radius(std::size_t i, double radius, double density) {
  const double mass = density * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
  r[i] = radius;
  m[i] = mass;
  inv_m[i] = 1 / mass;
  inv_i[i] = 1 / (0.4 * mass * radius * radius);
}

namespace {
template <class T>
void compact(std::vector<T>& a, const std::vector<char>& remove) {
  std::size_t k = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!remove[i]) a[k++] = a[i];
  a.resize(k);
}
}  // namespace

void Bodies::erase_if(const std::vector<char>& remove) {
  compact(x, remove); compact(v, remove); compact(w, remove);
  compact(f, remove); compact(t, remove);
  compact(r, remove); compact(m, remove); compact(inv_m, remove); compact(inv_i, remove);
  compact(material, remove); compact(kind, remove); compact(motion, remove);
  compact(dissipated, remove);
}

}  // namespace talus
