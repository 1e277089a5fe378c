// Energy bookkeeping (energy.h): the terms of MODEL.md 4 at time t, over a world or a region.
#include "energy.h"

#include "world.h"

namespace talus {

Energy measure_energy(const World& world, const Region& region) {
  const Bodies& B = world.bodies();
  const ContactSet& cs = world.contacts();
  const double dt = world.dt();
  const Vec3 g = world.settings().gravity;
  auto inside = [&](const Vec3& p) { return !region || region(p); };

  std::vector<Vec3> x(B.size());
  std::vector<char> in(B.size());
  Energy e;
  std::vector<std::size_t> contacts_of(B.size(), 0);
  for (std::size_t i = 0; i < B.size(); ++i) {
    Vec3 v = B.v[i], w = B.w[i];
    x[i] = B.x[i];
    if (B.motion[i] == Motion::fixed) {
      v.setZero();
      w.setZero();
    } else if (world.steps() > 0) {
      x[i] -= v * dt;
      if (B.motion[i] == Motion::dynamic) {
        v -= 0.5 * dt * (B.f[i] * B.inv_m[i] + g);
        w -= 0.5 * dt * (B.t[i] * B.inv_i[i]);
      }
    }
    in[i] = inside(x[i]);
    if (!in[i]) continue;
    const double kin = 0.5 * B.m[i] * v.squaredNorm() + 0.5 * B.inertia(i) * w.squaredNorm();
    (B.kind[i] == Kind::grain ? e.ek : e.ekb) += kin;
    e.emgh -= B.m[i] * g.dot(x[i]);
    e.eds += B.dissipated[i][0];
    e.edb += B.dissipated[i][1];
    e.edt += B.dissipated[i][2];
  }
  auto count = [&](const Contact& c, const Vec3& point) {
    if (!inside(point)) return;
    e.es += c.strain_energy();
    ++e.contacts;
    e.sliding += (c.state & kSliding) != 0;
    e.rolling += (c.state & (kBending | kTwisting)) != 0;
  };
  for (const Contact& c : cs.pairs) {
    if (!c.touching()) continue;
    count(c, x[c.a] + (B.r[c.a] - 0.5 * c.un) * c.n);
    ++contacts_of[c.a];
    ++contacts_of[c.b];
  }
  for (const Contact& c : cs.walls) {
    if (!c.touching()) continue;
    count(c, x[c.a] - (B.r[c.a] - 0.5 * c.un) * c.n);
    ++contacts_of[c.a];
  }
  std::size_t sum = 0;
  for (std::size_t i = 0; i < world.grain_count(); ++i)
    if (in[i]) {
      ++e.grains;
      sum += contacts_of[i];
    }
  e.coordination = e.grains ? double(sum) / double(e.grains) : 0.0;
  return e;
}

}  // namespace talus
