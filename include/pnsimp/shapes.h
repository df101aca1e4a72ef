// pnsimp — generated test shapes, shared by tests, benchmarks and the demo.
#pragma once
#include "pnsimp/triangle_mesh.h"

namespace pnsimp::shapes {

/// Icosahedron subdivided `level` times (1-to-4), projected to the sphere of `radius` at the
/// origin. 20·4^level faces, closed, genus 0. Normals: the exact sphere normals.
TriangleMesh icosphere(int level, double radius = 1.0);

/// Axis-aligned cube [-s/2, s/2]^3 with every side an n×n grid of squares, 12·n² triangles,
/// closed, welded. Normals: angle-weighted.
TriangleMesh cube_grid(int n, double size = 1.0);

/// Flat square [0, s]^2 × {0} made of an n×n grid of squares (2n² triangles), one boundary loop.
/// Normals: +z.
TriangleMesh plane_grid(int n, double size = 1.0);

/// Torus around the z axis, major radius R, minor radius r, nu × nv quads. Closed, genus 1.
/// Normals: exact.
TriangleMesh torus(int nu, int nv, double major_radius = 1.0, double minor_radius = 0.35);

/// The demo shape: a capped cylinder, flat-bottomed with a sharp rim and a hemispherical dome on
/// top, radius 1, height 2 + 1; `segments` around (≥ 8). Closed, genus 0, curved and sharp regions.
TriangleMesh dome_cylinder(int segments);

}  // namespace pnsimp::shapes
