// trailbed-assets: writes the built-in meshes (Wavefront OBJ + MTL) of the
// worlds' asset catalogue into a directory. Every shape is seeded from its
// name, so the same build writes the same bytes; the committed files in
// assets/meshes are this program's output (a test checks it).
//
//   trailbed-assets OUT_DIR
//
// Each asset comes at full detail (<name>.obj) and, where coarse versions
// pay off at a distance, at lower levels of detail (<name>_lod1.obj,
// <name>_lod2.obj). The
// origin and size of each mesh follow worlds::BuiltinAssets(). Albedos are
// linear diffuse reflectances within the ranges measured for such surfaces
// (bark 0.1-0.35, white birch bark ~0.6, green leaves 0.05-0.2 in the
// visible, dry grass ~0.3, weathered wood 0.2-0.3, granite 0.25-0.3).

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "trail/worlds/objects.hpp"
#include "trail/common/random.hpp"

namespace {

using Eigen::Vector3d;
using trail::common::Rng;
constexpr double kPi = std::numbers::pi;

struct MaterialDef {
  std::string name;
  Vector3d albedo;
};

// The renderer tells surfaces apart by these names' prefixes: foliage_*
// and grass_* change with the season, deck_* is trail tread.
const MaterialDef kMaterials[] = {
    {"bark_spruce", {0.16, 0.11, 0.07}},     {"bark_beech", {0.32, 0.31, 0.28}},
    {"bark_birch", {0.60, 0.58, 0.53}},      {"foliage_conifer", {0.035, 0.085, 0.035}},
    {"foliage_broadleaf", {0.08, 0.17, 0.045}}, {"foliage_birch", {0.11, 0.21, 0.055}},
    {"foliage_bush", {0.065, 0.15, 0.045}},  {"grass_short", {0.09, 0.19, 0.045}},
    {"grass_tall", {0.36, 0.28, 0.17}},      {"rock", {0.27, 0.26, 0.24}},
    {"bark_log", {0.19, 0.14, 0.09}},        {"wood_cut", {0.46, 0.35, 0.22}},
    {"deck_planks", {0.27, 0.20, 0.13}},     {"wood_railing", {0.24, 0.18, 0.11}},
    {"robot_body", {0.06, 0.06, 0.065}},     {"robot_tyre", {0.03, 0.03, 0.03}},
    {"robot_metal", {0.45, 0.45, 0.47}},
};

int MaterialIndex(const std::string& name) {
  for (size_t i = 0; i < std::size(kMaterials); ++i)
    if (kMaterials[i].name == name) return static_cast<int>(i);
  throw std::logic_error("no material " + name);
}

// A triangle mesh with one normal per vertex and a material per triangle.
struct Mesh {
  std::vector<Vector3d> v, n;
  std::vector<std::array<int, 3>> f;
  std::vector<int> material;

  int Vertex(const Vector3d& p, const Vector3d& normal) {
    v.push_back(p);
    n.push_back(normal.normalized());
    return static_cast<int>(v.size()) - 1;
  }
  void Tri(int a, int b, int c, int m) {
    f.push_back({a, b, c});
    material.push_back(m);
  }
  // Appends `part` (its own vertices).
  void Append(const Mesh& part) {
    const int base = static_cast<int>(v.size());
    v.insert(v.end(), part.v.begin(), part.v.end());
    n.insert(n.end(), part.n.begin(), part.n.end());
    for (size_t k = 0; k < part.f.size(); ++k)
      Tri(part.f[k][0] + base, part.f[k][1] + base, part.f[k][2] + base, part.material[k]);
  }
  // Smooth normals from the faces (area-weighted), for shapes built without.
  void SmoothNormals() {
    n.assign(v.size(), Vector3d::Zero());
    for (const auto& t : f) {
      const Vector3d fn = (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]);
      for (int k : t) n[k] += fn;
    }
    for (auto& x : n) x = x.norm() > 1e-12 ? x.normalized() : Vector3d::UnitZ();
  }
};

// An orthonormal frame whose z is `axis`.
Eigen::Matrix3d FrameAlong(const Vector3d& axis) {
  const Vector3d z = axis.normalized();
  const Vector3d helper = std::abs(z.z()) < 0.9 ? Vector3d::UnitZ() : Vector3d::UnitX();
  const Vector3d x = helper.cross(z).normalized();
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = z.cross(x);
  r.col(2) = z;
  return r;
}

// A frustum from `base` along `axis` (its length), radii r0 -> r1, with
// `sides` facets, optional caps of material `cap_material` (-1: none).
Mesh Frustum(const Vector3d& base, const Vector3d& axis, double r0, double r1, int sides, int material,
             int cap_material = -1) {
  Mesh m;
  const Eigen::Matrix3d frame = FrameAlong(axis);
  const double length = axis.norm();
  const double slope = (r0 - r1) / length;
  for (int ring = 0; ring < 2; ++ring) {
    const double r = ring == 0 ? r0 : r1;
    for (int k = 0; k <= sides; ++k) {
      const double a = 2 * kPi * k / sides;
      const Vector3d radial = frame * Vector3d(std::cos(a), std::sin(a), 0);
      m.Vertex(base + ring * axis + r * radial, radial + slope * frame.col(2));
    }
  }
  for (int k = 0; k < sides; ++k) {
    const int a = k, b = k + 1, c = sides + 1 + k, d = sides + 2 + k;
    m.Tri(a, b, d, material);
    m.Tri(a, d, c, material);
  }
  if (cap_material >= 0) {
    for (int end = 0; end < 2; ++end) {
      const double r = end == 0 ? r0 : r1;
      if (r <= 0) continue;
      const Vector3d normal = (end == 0 ? -1.0 : 1.0) * frame.col(2);
      const Vector3d centre = base + end * axis;
      const int c = m.Vertex(centre, normal);
      const int first = static_cast<int>(m.v.size());
      for (int k = 0; k <= sides; ++k) {
        const double a = 2 * kPi * k / sides;
        m.Vertex(centre + r * (frame * Vector3d(std::cos(a), std::sin(a), 0)), normal);
      }
      for (int k = 0; k < sides; ++k)
        end == 0 ? m.Tri(c, first + k + 1, first + k, cap_material) : m.Tri(c, first + k, first + k + 1, cap_material);
    }
  }
  return m;
}

// A unit icosphere subdivided `levels` times.
Mesh Icosphere(int levels) {
  Mesh m;
  const double t = (1 + std::sqrt(5.0)) / 2;
  const Vector3d base[] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                           {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (const auto& p : base) m.Vertex(p.normalized(), p);
  const int faces[20][3] = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                            {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
                            {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  for (const auto& fc : faces) m.Tri(fc[0], fc[1], fc[2], 0);
  for (int l = 0; l < levels; ++l) {
    Mesh next;
    next.v = m.v;
    next.n = m.n;
    std::vector<std::pair<std::pair<int, int>, int>> mids;
    auto mid = [&](int a, int b) {
      const std::pair<int, int> key(std::min(a, b), std::max(a, b));
      for (const auto& [k, idx] : mids)
        if (k == key) return idx;
      const Vector3d p = (m.v[a] + m.v[b]).normalized();
      const int idx = next.Vertex(p, p);
      mids.push_back({key, idx});
      return idx;
    };
    for (const auto& fc : m.f) {
      const int a = mid(fc[0], fc[1]), b = mid(fc[1], fc[2]), c = mid(fc[2], fc[0]);
      next.Tri(fc[0], a, c, 0);
      next.Tri(fc[1], b, a, 0);
      next.Tri(fc[2], c, b, 0);
      next.Tri(a, b, c, 0);
    }
    m = next;
  }
  return m;
}

// A lumpy ellipsoid: an icosphere with seeded radial noise, scaled and moved.
Mesh Blob(Rng& rng, int levels, const Vector3d& centre, const Vector3d& radii, double lumpiness, int material,
          double flatten_below = -1e9) {
  Mesh m = Icosphere(levels);
  // Radial noise from a few random directional lobes: smooth, seeded.
  std::array<std::pair<Vector3d, double>, 6> lobes;
  for (auto& [dir, amp] : lobes) {
    dir = Vector3d(rng.Normal(), rng.Normal(), rng.Normal()).normalized();
    amp = rng.Uniform(-1, 1) * lumpiness;
  }
  for (auto& p : m.v) {
    double r = 1;
    for (const auto& [dir, amp] : lobes) r += amp * std::pow(std::max(0.0, p.dot(dir)), 3);
    p = centre + (p * r).cwiseProduct(radii);
    p.z() = std::max(p.z(), flatten_below);
  }
  for (auto& mat : m.material) mat = material;
  m.SmoothNormals();
  return m;
}

Mesh Box(const Vector3d& lo, const Vector3d& hi, int material) {
  Mesh m;
  const Vector3d c[8] = {{lo.x(), lo.y(), lo.z()}, {hi.x(), lo.y(), lo.z()}, {hi.x(), hi.y(), lo.z()},
                         {lo.x(), hi.y(), lo.z()}, {lo.x(), lo.y(), hi.z()}, {hi.x(), lo.y(), hi.z()},
                         {hi.x(), hi.y(), hi.z()}, {lo.x(), hi.y(), hi.z()}};
  const int quads[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {2, 3, 7, 6}, {1, 2, 6, 5}, {3, 0, 4, 7}};
  const Vector3d normals[6] = {-Vector3d::UnitZ(), Vector3d::UnitZ(), -Vector3d::UnitY(),
                               Vector3d::UnitY(),  Vector3d::UnitX(), -Vector3d::UnitX()};
  for (int q = 0; q < 6; ++q) {
    const int a = m.Vertex(c[quads[q][0]], normals[q]), b = m.Vertex(c[quads[q][1]], normals[q]);
    const int d = m.Vertex(c[quads[q][2]], normals[q]), e = m.Vertex(c[quads[q][3]], normals[q]);
    m.Tri(a, b, d, material);
    m.Tri(a, d, e, material);
  }
  return m;
}

// One grass blade from `root`, leaning along `lean`, in `segments` pieces.
Mesh Blade(const Vector3d& root, double height, double width, const Vector3d& lean, int segments, int material) {
  Mesh m;
  const Vector3d side = Vector3d::UnitZ().cross(lean).normalized();
  const Vector3d normal = side.cross(Vector3d::UnitZ() + lean).normalized();
  for (int k = 0; k <= segments; ++k) {
    const double t = static_cast<double>(k) / segments;
    const Vector3d centre = root + Vector3d(0, 0, height * t) + lean * height * t * t;
    const double w = 0.5 * width * (1 - t);
    m.Vertex(centre - w * side, normal);
    m.Vertex(centre + w * side, normal);
  }
  for (int k = 0; k < segments; ++k) {
    m.Tri(2 * k, 2 * k + 1, 2 * k + 3, material);
    m.Tri(2 * k, 2 * k + 3, 2 * k + 2, material);
  }
  return m;
}

// ------------------------------------------------------------------ assets

struct Asset {
  std::string name;
  Mesh full, lod1, lod2;  // coarser versions; empty: none
};

const trail::worlds::AssetInfo& Info(const std::string& name) {
  return trail::worlds::BuiltinAssets()[*trail::worlds::FindBuiltinAsset(name)];
}

Rng RngFor(const std::string& name) { return Rng(trail::common::StreamSeed(2026, name)); }

// A spruce: a tapered trunk and stacked, drooping cones of needles.
Mesh Spruce(const std::string& name, int tiers, int sides) {
  const auto& a = Info(name);
  Rng rng = RngFor(name + std::to_string(sides));
  const double h = a.height_m, r = a.radius_m;
  Mesh m = Frustum({0, 0, -0.3}, {0, 0, 0.35 * h + 0.3}, a.solid_radius_m, 0.5 * a.solid_radius_m, sides / 2 + 2,
                   MaterialIndex("bark_spruce"));
  const int needles = MaterialIndex("foliage_conifer");
  const double crown_base = 0.15 * h;
  for (int t = 0; t < tiers; ++t) {
    const double u0 = static_cast<double>(t) / tiers;
    const double z0 = crown_base + (h - crown_base) * u0 * 0.92;
    const double tier_h = (h - crown_base) * (1.6 / tiers) * (t + 1 == tiers ? 1.2 : 1.0);
    const double radius = r * (1.0 - 0.85 * u0) * rng.Uniform(0.9, 1.1);
    // The cone's rim droops below its base ring.
    Mesh cone;
    const int apex = cone.Vertex({0, 0, std::min(h, z0 + tier_h)}, Vector3d::UnitZ());
    for (int k = 0; k <= sides; ++k) {
      const double ang = 2 * kPi * k / sides + rng.Uniform(-0.1, 0.1) * (k % sides != 0);
      const double rr = radius * (k % sides == 0 ? 1.0 : rng.Uniform(0.85, 1.1));
      cone.Vertex({rr * std::cos(ang), rr * std::sin(ang), z0 - 0.1 * radius}, Vector3d::Zero());
    }
    const int centre = cone.Vertex({0, 0, z0 + 0.15 * radius}, -Vector3d::UnitZ());
    for (int k = 0; k < sides; ++k) {
      cone.Tri(apex, 1 + k, 2 + k, needles);
      cone.Tri(centre, 2 + k, 1 + k, needles);
    }
    cone.SmoothNormals();
    m.Append(cone);
  }
  return m;
}

// A broadleaf tree: trunk, a few limbs, a crown of lumpy leaf clusters.
Mesh Broadleaf(const std::string& name, const std::string& bark, const std::string& leaves, int clusters,
               int levels, double crown_base_fraction, double slenderness) {
  const auto& a = Info(name);
  Rng rng = RngFor(name + std::to_string(clusters));
  const double h = a.height_m, r = a.radius_m;
  const int bark_m = MaterialIndex(bark), leaf_m = MaterialIndex(leaves);
  const double crown_base = crown_base_fraction * h;
  Mesh m = Frustum({0, 0, -0.3}, {0, 0, crown_base + 0.3 + 0.25 * (h - crown_base)}, a.solid_radius_m,
                   0.45 * a.solid_radius_m, levels > 0 ? 8 : 5, bark_m);
  const int limbs = clusters > 1 ? 3 : 0;  // hidden inside a single-blob crown
  for (int k = 0; k < limbs; ++k) {
    const double ang = 2 * kPi * (k + rng.Uniform(0, 0.5)) / limbs;
    const Vector3d dir(std::cos(ang) * 0.55 * r, std::sin(ang) * 0.55 * r, 0.35 * (h - crown_base));
    m.Append(Frustum({0, 0, crown_base * rng.Uniform(0.9, 1.1)}, dir, 0.4 * a.solid_radius_m,
                     0.12 * a.solid_radius_m, 5, bark_m));
  }
  // Leaf clusters fill an ellipsoidal crown.
  const Vector3d crown_centre(0, 0, crown_base + 0.5 * (h - crown_base));
  const Vector3d crown_radii(r, r, 0.5 * (h - crown_base));
  if (clusters <= 1) {
    m.Append(Blob(rng, levels, crown_centre, crown_radii, 0.25, leaf_m));
    return m;
  }
  for (int c = 0; c < clusters; ++c) {
    // Points spread over the crown: a golden-angle spiral, jittered.
    const double u = (c + 0.5) / clusters;
    const double z = 1 - 2 * u, ring = std::sqrt(1 - z * z), ang = c * 2.399963;
    const Vector3d dir(ring * std::cos(ang), ring * std::sin(ang), z * 0.8);
    const double size = rng.Uniform(0.45, 0.6) / slenderness;
    const Vector3d centre = crown_centre + (0.55 * dir).cwiseProduct(crown_radii);
    m.Append(Blob(rng, levels, centre, size * Vector3d(r, r, 0.6 * (h - crown_base) * slenderness), 0.3, leaf_m));
  }
  return m;
}

Mesh Bush(const std::string& name, int clusters, int levels) {
  const auto& a = Info(name);
  Rng rng = RngFor(name + std::to_string(clusters));
  const int leaf = MaterialIndex("foliage_bush");
  Mesh m;
  for (int c = 0; c < clusters; ++c) {
    const double ang = 2 * kPi * c / clusters + rng.Uniform(0, 1);
    const double off = clusters > 1 ? 0.45 * a.radius_m : 0.0;
    const Vector3d centre(off * std::cos(ang), off * std::sin(ang), 0.5 * a.height_m * rng.Uniform(0.8, 1.0));
    const double rr = (clusters > 1 ? 0.6 : 1.0) * a.radius_m;
    m.Append(Blob(rng, levels, centre, Vector3d(rr, rr, 0.55 * a.height_m), 0.3, leaf, 0.0));
  }
  return m;
}

Mesh Grass(const std::string& name, const std::string& material, int blades, int segments) {
  const auto& a = Info(name);
  Rng rng = RngFor(name + std::to_string(blades));
  const int mat = MaterialIndex(material);
  Mesh m;
  for (int b = 0; b < blades; ++b) {
    const double ang = 2 * kPi * (b + rng.Uniform(0, 0.7)) / blades;
    const double spread = rng.Uniform(0.1, 0.35) * a.radius_m;
    const Vector3d root(spread * std::cos(ang), spread * std::sin(ang), -0.02);
    const double lean = rng.Uniform(0.15, 0.45);
    m.Append(Blade(root, a.height_m * rng.Uniform(0.7, 1.0), rng.Uniform(0.012, 0.025) * (a.height_m / 0.35),
                   Vector3d(std::cos(ang), std::sin(ang), 0) * lean, segments, mat));
  }
  return m;
}

Mesh Rock(const std::string& name, int levels) {
  const auto& a = Info(name);
  Rng rng = RngFor(name);  // same shape at both levels of detail
  // The sunk lower part keeps the rock seated on sloping ground.
  return Blob(rng, levels, {0, 0, 0.4 * a.height_m}, {a.radius_m, 0.8 * a.radius_m, 0.6 * a.height_m}, 0.35,
              MaterialIndex("rock"), -0.15 * a.height_m);
}

// A log along x, centred on its axis, with cut ends; a branch adds twigs.
Mesh Log(const std::string& name, int sides, int twigs) {
  const auto& a = Info(name);
  Rng rng = RngFor(name);
  const double half = 0.5 * a.length_m, r = a.solid_radius_m;
  Mesh m = Frustum({-half, 0, 0}, {a.length_m, 0, 0}, r, 0.85 * r, sides, MaterialIndex("bark_log"),
                   MaterialIndex("wood_cut"));
  for (int t = 0; t < twigs; ++t) {
    const double x = rng.Uniform(-0.7, 0.7) * half;
    const double ang = rng.Uniform(0, 2 * kPi);
    // Stubs point down (the branch rests on them) and sideways.
    const Vector3d dir = t < 2 ? Vector3d(0.1, 0.15 * (t == 0 ? 1 : -1), -0.33) : Vector3d(0.3, 0.5 * std::cos(ang), 0.4 * std::sin(ang));
    m.Append(Frustum({x, 0, 0}, dir, 0.6 * r, 0.25 * r, 5, MaterialIndex("bark_log"), -1));
  }
  return m;
}

// Half a log lying flat side down, origin on the ground.
Mesh SplitLog(int sides) {
  const auto& a = Info("split_log");
  const double half = 0.5 * a.length_m, r = a.solid_radius_m;
  const int bark = MaterialIndex("bark_log"), wood = MaterialIndex("wood_cut");
  Mesh m;
  // Curved bark: a half ring from y = -r to y = +r over the top.
  for (int k = 0; k <= sides; ++k) {
    const double ang = kPi * k / sides;
    const Vector3d radial(0, std::cos(ang), std::sin(ang));
    m.Vertex({-half, r * radial.y(), a.height_m * radial.z()}, radial);
    m.Vertex({half, r * radial.y(), a.height_m * radial.z()}, radial);
  }
  for (int k = 0; k < sides; ++k) {
    m.Tri(2 * k, 2 * k + 1, 2 * k + 3, bark);
    m.Tri(2 * k, 2 * k + 3, 2 * k + 2, bark);
  }
  // Cut ends (fans) and the flat split face underneath.
  for (int end = 0; end < 2; ++end) {
    const double x = end == 0 ? -half : half;
    const Vector3d normal(end == 0 ? -1 : 1, 0, 0);
    const int c = m.Vertex({x, 0, 0}, normal);
    const int first = static_cast<int>(m.v.size());
    for (int k = 0; k <= sides; ++k) {
      const double ang = kPi * k / sides;
      m.Vertex({x, r * std::cos(ang), a.height_m * std::sin(ang)}, normal);
    }
    for (int k = 0; k < sides; ++k)
      end == 0 ? m.Tri(c, first + k, first + k + 1, wood) : m.Tri(c, first + k + 1, first + k, wood);
  }
  m.Append(Box({-half, -r, -0.01}, {half, r, 0.0}, wood));
  return m;
}

// Deck: planks across a 2 m stretch (along x), 1.8 m wide, top at z = 0,
// on two stringers.
Mesh Deck() {
  const int planks_m = MaterialIndex("deck_planks"), beam = MaterialIndex("wood_railing");
  Rng rng = RngFor("bridge_deck");
  Mesh m;
  const int planks = 13;
  const double pitch = 2.0 / planks, gap = 0.012;
  for (int k = 0; k < planks; ++k) {
    const double x0 = -1.0 + k * pitch + 0.5 * gap, x1 = -1.0 + (k + 1) * pitch - 0.5 * gap;
    const double sag = rng.Uniform(-0.006, 0.0);
    m.Append(Box({x0, -0.9, -0.05 + sag}, {x1, 0.9, sag}, planks_m));
  }
  for (double y : {-0.6, 0.6}) m.Append(Box({-1.0, y - 0.06, -0.27}, {1.0, y + 0.06, -0.05}, beam));
  return m;
}

Mesh Robot() {
  const int body = MaterialIndex("robot_body"), tyre = MaterialIndex("robot_tyre"), metal = MaterialIndex("robot_metal");
  // Segway RMP 400: ~1.2 x 0.76 m footprint, 0.27 m wheel radius (the
  // papers' robot), a mast carrying the cameras.
  Mesh m = Box({-0.55, -0.26, 0.18}, {0.55, 0.26, 0.5}, body);
  m.Append(Box({-0.5, -0.24, 0.5}, {0.5, 0.24, 0.56}, metal));
  for (double x : {-0.3, 0.3})
    for (double y : {-0.31, 0.31})
      m.Append(Frustum({x, y - 0.1, 0.27}, {0, 0.2, 0}, 0.27, 0.27, 16, tyre, metal));
  m.Append(Frustum({0.35, 0, 0.56}, {0, 0, 0.55}, 0.025, 0.025, 8, metal));
  m.Append(Box({0.3, -0.09, 1.05}, {0.42, 0.09, 1.11}, body));  // camera bar
  m.Append(Box({0.45, -0.08, 0.42}, {0.6, 0.08, 0.56}, metal));  // SICK LMS 291 at ~0.5 m
  return m;
}

std::vector<Asset> MakeAssets() {
  std::vector<Asset> out;
  // Far trees and bushes (lod2): one cone or one lumpy icosahedron.
  out.push_back({"spruce_small", Spruce("spruce_small", 5, 10), Spruce("spruce_small", 3, 6), Spruce("spruce_small", 1, 5)});
  out.push_back({"spruce_large", Spruce("spruce_large", 7, 12), Spruce("spruce_large", 3, 6), Spruce("spruce_large", 1, 5)});
  auto broadleaf = [](const char* name, const char* bark, const char* leaves, int clusters, double base, double slender) {
    return Asset{name, Broadleaf(name, bark, leaves, clusters, 1, base, slender), Broadleaf(name, bark, leaves, 1, 1, base, slender),
                 Broadleaf(name, bark, leaves, 1, 0, base, slender)};
  };
  out.push_back(broadleaf("beech_small", "bark_beech", "foliage_broadleaf", 4, 0.3, 1.0));
  out.push_back(broadleaf("beech_large", "bark_beech", "foliage_broadleaf", 5, 0.3, 1.0));
  out.push_back(broadleaf("birch", "bark_birch", "foliage_birch", 4, 0.35, 1.3));
  out.push_back({"bush_round", Bush("bush_round", 3, 1), Bush("bush_round", 1, 1), Bush("bush_round", 1, 0)});
  out.push_back({"bush_wide", Bush("bush_wide", 4, 1), Bush("bush_wide", 1, 1), Bush("bush_wide", 1, 0)});
  // Grass is the most numerous mesh: few triangles per tuft (llvmpipe pays
  // ~0.15 us per small triangle on screen).
  out.push_back({"grass_tuft", Grass("grass_tuft", "grass_short", 6, 2), Grass("grass_tuft", "grass_short", 3, 1), {}});
  out.push_back({"tall_grass", Grass("tall_grass", "grass_tall", 9, 2), Grass("tall_grass", "grass_tall", 4, 1), {}});
  out.push_back({"rock_small", Rock("rock_small", 2), Rock("rock_small", 1), {}});
  out.push_back({"rock_large", Rock("rock_large", 2), Rock("rock_large", 1), {}});
  out.push_back({"log", Log("log", 12, 0), {}, {}});
  out.push_back({"branch", Log("branch", 6, 4), {}, {}});
  out.push_back({"split_log", SplitLog(8), {}, {}});
  out.push_back({"bridge_deck", Deck(), {}, {}});
  out.push_back({"bridge_post", Box({-0.05, -0.05, -3.0}, {0.05, 0.05, 1.0}, MaterialIndex("wood_railing")), {}, {}});
  out.push_back({"bridge_rail", Box({-1.0, -0.03, -0.04}, {1.0, 0.03, 0.04}, MaterialIndex("wood_railing")), {}, {}});
  out.push_back({"rmp400", Robot(), {}, {}});
  return out;
}

// Fixed-point text, without "-0.00000".
std::string Num(double x) {
  if (std::abs(x) < 5e-6) x = 0;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.5f", x);
  return buf;
}

std::string ObjText(const Mesh& m, const std::string& name) {
  std::ostringstream out;
  out << "# trailbed asset " << name << ", written by trailbed-assets (assets/generator); do not edit\n";
  out << "mtllib materials.mtl\no " << name << "\n";
  for (const auto& p : m.v) out << "v " << Num(p.x()) << ' ' << Num(p.y()) << ' ' << Num(p.z()) << '\n';
  for (const auto& p : m.n) out << "vn " << Num(p.x()) << ' ' << Num(p.y()) << ' ' << Num(p.z()) << '\n';
  // Faces grouped by material, in material order.
  for (size_t mat = 0; mat < std::size(kMaterials); ++mat) {
    bool any = false;
    for (size_t k = 0; k < m.f.size(); ++k) {
      if (m.material[k] != static_cast<int>(mat)) continue;
      if (!any) out << "usemtl " << kMaterials[mat].name << '\n';
      any = true;
      out << 'f';
      for (int idx : m.f[k]) out << ' ' << idx + 1 << "//" << idx + 1;
      out << '\n';
    }
  }
  return out.str();
}

std::string MtlText() {
  std::ostringstream out;
  out << "# trailbed asset materials, written by trailbed-assets; Kd = linear diffuse albedo\n";
  for (const auto& m : kMaterials)
    out << "newmtl " << m.name << "\nKd " << Num(m.albedo.x()) << ' ' << Num(m.albedo.y()) << ' ' << Num(m.albedo.z())
        << "\nKa 0 0 0\nKs 0 0 0\nillum 1\n\n";
  return out.str();
}

void Write(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    if (!out) throw std::runtime_error(path.string() + ": cannot write");
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: trailbed-assets OUT_DIR\n  writes the built-in meshes (OBJ + materials.mtl) into OUT_DIR\n";
    return 2;
  }
  try {
    const std::filesystem::path dir(argv[1]);
    std::filesystem::create_directories(dir);
    Write(dir / "materials.mtl", MtlText());
    int files = 1;
    for (const Asset& a : MakeAssets()) {
      Write(dir / (a.name + ".obj"), ObjText(a.full, a.name));
      ++files;
      if (!a.lod1.f.empty()) {
        Write(dir / (a.name + "_lod1.obj"), ObjText(a.lod1, a.name + "_lod1"));
        ++files;
      }
      if (!a.lod2.f.empty()) {
        Write(dir / (a.name + "_lod2.obj"), ObjText(a.lod2, a.name + "_lod2"));
        ++files;
      }
    }
    std::cout << "trailbed-assets: wrote " << files << " files to " << dir.string() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "trailbed-assets: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
