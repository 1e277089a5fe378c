// What a prepared bed is like (MODEL.md 5.1; the issue "The bed decides the first impact"): its
// porosity and coordination over depth, the porosity of its top grain layers against its
// interior, the free surface over the central area, and the grains that touch nothing. A pure
// function of the grains' positions and radii, so a sample read back from the cache reports
// exactly what its deposition did.
//
// Contacts are read from the geometry (a grain touches another or a wall where they overlap:
// a settled bed rests on its overlaps). The porosity of a slice (the profile, the top layers) is
// exact over the box's whole cross-section (sphere caps; in 2D the disks the spheres cut from the
// plane y = 0), so the walls' looser packing is part of it; the interior porosity keeps its
// definition of the sample summary, sampled: one point per cell of side R_m / 4, jittered within
// its cell (stratified, with a fixed hash: the same every run, and no aliasing with a regular
// packing), in a box 2 r_max away from the walls, the bottom and the surface.
#pragma once
#include <cstddef>
#include <vector>

#include "scenes/medium.h"
#include "vec.h"

namespace talus {

struct BedSlice {
  double z_lo = 0, z_hi = 0;
  double porosity = 0;      // void fraction of the slice over the whole box
  double coordination = 0;  // mean contacts (grains and walls) of the grains centred in the slice
  std::size_t grains = 0;   // grains centred in the slice
};

struct BedSurface {
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;  // the central area: the middle half of the box (2D: y unused)
  std::size_t columns = 0;                // columns of width 4 R_m with a grain in them
  double mean = 0, min = 0, max = 0;      // of the columns' highest grain top [m]
  double roughness = 0;                   // r.m.s. of the column heights about their mean [m]
};

struct BedQuality {
  double slice = 0;              // slice thickness [m]: R_m
  std::vector<BedSlice> profile; // from the bottom up to the mean free surface
  double top_lo = 0, top_hi = 0; // the top two grain layers: 4 R_m below the mean free surface
  double top_porosity = 0;
  double interior_porosity = 0;  // 2 r_max away from the walls, the bottom and the surface
  BedSurface surface;
  std::size_t contacts = 0;      // grain-grain and grain-wall
  std::size_t floating = 0;      // grains touching nothing
  double floating_fraction = 0;
};

// `height`: the bed's free-surface height (surface_height of deposition.h).
BedQuality bed_quality(const Medium& medium, double height, const std::vector<Vec3>& x,
                       const std::vector<double>& r);

// Porosity of the interior: 2 r_max away from the walls, the bottom and the surface (a third of
// the height for layers thinner than 6 r_max).
double interior_porosity(const Medium& medium, double height, const std::vector<Vec3>& x,
                         const std::vector<double>& r);

}  // namespace talus
