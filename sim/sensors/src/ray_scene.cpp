#include "trail/sensors/ray_scene.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "trail/render/mesh_library.hpp"

namespace trail::sensors {

using render::BuiltinMeshDirectory;
using render::LoadMesh;
using render::MeshData;
using render::SurfaceRole;
namespace {

HitKind KindOf(worlds::AssetClass c) {
  switch (c) {
    case worlds::AssetClass::kTree:
    case worlds::AssetClass::kBush:
    case worlds::AssetClass::kGrass: return HitKind::kVegetation;
    case worlds::AssetClass::kBridge: return HitKind::kBridge;
    default: return HitKind::kObstacle;
  }
}

// Embree reports misuse and exhaustion through this callback; both are bugs
// or fatal here, and an exception must not cross its C frames.
void AbortOnError(void*, RTCError code, const char* text) {
  std::fprintf(stderr, "embree error %d: %s\n", static_cast<int>(code), text ? text : "");
  std::abort();
}

// A ray parallel to an axis that lies exactly in a cell's face slips
// through Embree's instance boxes (0 * inf in the slab test): such
// direction components are tilted by 1e-6 (8 um at 8 m).
float Component(double c) { return static_cast<float>(std::abs(c) < 1e-6 ? std::copysign(1e-6, c) : c); }

}  // namespace

struct RayScene::Impl {
  // The world cut into square cells: each holds its terrain and the meshes
  // of the instances standing in it, baked into one triangle geometry in
  // cell-local coordinates (float precision kept far from the origin) and
  // built into its own BVH once, when it first comes into range. The scene
  // queried is a small top level over the cells around the sensors.
  struct Cell {
    RTCScene scene{nullptr};
    Eigen::Vector3d origin{0, 0, 0};
    std::vector<int> instance_of_triangle;  // -1: terrain
    long triangles{0};
    int last_used{0};
  };

  const worlds::World& world;
  double cell_m;
  RTCDevice device{nullptr};
  std::vector<MeshData> asset_mesh;
  std::vector<HitKind> asset_kind;
  std::vector<char> asset_loaded;
  std::unordered_map<std::int64_t, std::vector<int>> instances_in_cell;
  // How far (m) the meshes of a cell's instances reach out of its square,
  // and the most of any cell.
  std::unordered_map<std::int64_t, double> overhang;
  double overhang_max{0};
  std::unordered_map<std::int64_t, Cell> cells;
  // The current top level and the cells in it (instance id -> cell).
  RTCScene scene{nullptr};
  std::vector<const Cell*> top_cells;
  std::vector<std::int64_t> top_keys;  // sorted
  Eigen::Vector3d top_origin{0, 0, 0};  // top-level coordinates are relative to it
  int rebuilds{0};

  Impl(const worlds::World& w, double cell) : world(w), cell_m(cell) {}

  // What a hit was: the ground or which instance, and the normal facing the ray.
  void Decode(unsigned geom, unsigned inst, unsigned prim, float tfar, Eigen::Vector3f n, const Eigen::Vector3d& dir,
              RayHit* out) const {
    if (geom == RTC_INVALID_GEOMETRY_ID || inst >= top_cells.size()) return;
    out->range = tfar;
    const int instance = top_cells[inst]->instance_of_triangle[prim];
    if (instance >= 0) {
      out->instance = instance;
      out->kind = asset_kind[world.instances()[static_cast<size_t>(instance)].asset];
    } else {
      out->kind = HitKind::kGround;
    }
    // Cells are only translated: the normal is already in world axes.
    n.normalize();
    if (n.dot(dir.cast<float>()) > 0) n = -n;
    out->normal = n;
  }

  static std::int64_t Key(int cx, int cy) {
    return static_cast<std::int64_t>(static_cast<std::uint64_t>(static_cast<std::uint32_t>(cx)) << 32 |
                                     static_cast<std::uint32_t>(cy));
  }

  Cell BuildCell(int cx, int cy) const {
    Cell c;
    const double x0 = cx * cell_m, y0 = cy * cell_m;
    c.origin = Eigen::Vector3d(x0, y0, 0.0);
    std::vector<float> v;
    std::vector<unsigned> idx;
    // Terrain over the cell, in the heightfield's own split (the diagonal
    // from (i+1, j) to (i, j+1)).
    const worlds::Heightfield& hf = world.terrain();
    const double h = hf.cell();
    const int i0 = std::clamp(static_cast<int>(std::floor((x0 - hf.origin().x()) / h)), 0, hf.nx() - 1);
    const int i1 = std::clamp(static_cast<int>(std::ceil((x0 + cell_m - hf.origin().x()) / h)), 0, hf.nx() - 1);
    const int j0 = std::clamp(static_cast<int>(std::floor((y0 - hf.origin().y()) / h)), 0, hf.ny() - 1);
    const int j1 = std::clamp(static_cast<int>(std::ceil((y0 + cell_m - hf.origin().y()) / h)), 0, hf.ny() - 1);
    const int nx = i1 - i0 + 1, ny = j1 - j0 + 1;
    if (nx >= 2 && ny >= 2) {
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          const Eigen::Vector3f p = (hf.Vertex(i0 + i, j0 + j) - c.origin).cast<float>();
          v.insert(v.end(), p.data(), p.data() + 3);
        }
      for (int j = 0; j + 1 < ny; ++j)
        for (int i = 0; i + 1 < nx; ++i) {
          const unsigned a = static_cast<unsigned>(j * nx + i), b = a + 1, d = a + static_cast<unsigned>(nx), e = d + 1;
          const unsigned tri[6] = {a, b, d, b, e, d};
          idx.insert(idx.end(), tri, tri + 6);
        }
    }
    c.instance_of_triangle.assign(idx.size() / 3, -1);
    const auto it = instances_in_cell.find(Key(cx, cy));
    if (it != instances_in_cell.end())
      for (int i : it->second) {
        const auto& in = world.instances()[static_cast<size_t>(i)];
        const MeshData& mesh = asset_mesh[in.asset];
        const Eigen::Matrix3f R = Eigen::AngleAxisf(in.yaw, Eigen::Vector3f::UnitZ()).toRotationMatrix();
        const Eigen::Vector3f t = (in.position.cast<double>() - c.origin).cast<float>();
        const auto base = static_cast<unsigned>(v.size() / 3);
        for (const Eigen::Vector3f& p : mesh.positions) {
          const Eigen::Vector3f q = R * p.cwiseProduct(in.scale) + t;
          v.insert(v.end(), q.data(), q.data() + 3);
        }
        for (std::uint32_t k : mesh.indices) idx.push_back(base + k);
        c.instance_of_triangle.insert(c.instance_of_triangle.end(), mesh.triangles(), i);
      }
    c.triangles = static_cast<long>(idx.size() / 3);
    c.scene = rtcNewScene(device);
    rtcSetSceneFlags(c.scene, RTC_SCENE_FLAG_ROBUST);  // watertight: no ray slips between terrain triangles
    rtcSetSceneBuildQuality(c.scene, RTC_BUILD_QUALITY_HIGH);
    if (!idx.empty()) {
      RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
      auto* vb = static_cast<float*>(
          rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), v.size() / 3));
      std::copy(v.begin(), v.end(), vb);
      auto* ib = static_cast<unsigned*>(
          rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), idx.size() / 3));
      std::copy(idx.begin(), idx.end(), ib);
      rtcCommitGeometry(g);
      rtcAttachGeometry(c.scene, g);
      rtcReleaseGeometry(g);
    }
    rtcCommitScene(c.scene);
    return c;
  }

  // Keys of the cells with terrain or meshes within `radius` of `centre`
  // (a square), sorted.
  std::vector<std::int64_t> CellsNear(const Eigen::Vector3d& centre, double radius) const {
    std::vector<std::int64_t> keys;
    const double pad = radius + overhang_max;
    const int cx0 = static_cast<int>(std::floor((centre.x() - pad) / cell_m));
    const int cx1 = static_cast<int>(std::floor((centre.x() + pad) / cell_m));
    const int cy0 = static_cast<int>(std::floor((centre.y() - pad) / cell_m));
    const int cy1 = static_cast<int>(std::floor((centre.y() + pad) / cell_m));
    for (int cy = cy0; cy <= cy1; ++cy)
      for (int cx = cx0; cx <= cx1; ++cx) {
        const auto it = overhang.find(Key(cx, cy));
        const double r = radius + (it == overhang.end() ? 0.0 : it->second);
        // Distance from the centre to the cell's square, per axis.
        const double dx = std::max({cx * cell_m - centre.x(), centre.x() - (cx + 1) * cell_m, 0.0});
        const double dy = std::max({cy * cell_m - centre.y(), centre.y() - (cy + 1) * cell_m, 0.0});
        if (dx <= r && dy <= r) keys.push_back(Key(cx, cy));
      }
    std::sort(keys.begin(), keys.end());
    return keys;
  }

  void Rebuild(const std::vector<std::int64_t>& keys, const Eigen::Vector3d& centre) {
    ++rebuilds;
    if (scene) rtcReleaseScene(scene);
    scene = rtcNewScene(device);
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
    top_cells.clear();
    top_keys = keys;
    top_origin = Eigen::Vector3d(std::floor(centre.x() / cell_m) * cell_m, std::floor(centre.y() / cell_m) * cell_m, 0.0);
    for (std::int64_t key : keys) {
        const int cx = static_cast<int>(key >> 32), cy = static_cast<int>(static_cast<std::int32_t>(key & 0xffffffff));
        auto it = cells.find(key);
        if (it == cells.end()) it = cells.emplace(key, BuildCell(cx, cy)).first;
        Cell& c = it->second;
        c.last_used = rebuilds;
        RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
        rtcSetGeometryInstancedScene(g, c.scene);
        const float xfm[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, static_cast<float>(c.origin.x() - top_origin.x()),
                               static_cast<float>(c.origin.y() - top_origin.y()), 0.0f};
        rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
        rtcCommitGeometry(g);
        rtcAttachGeometryByID(scene, g, static_cast<unsigned>(top_cells.size()));
        rtcReleaseGeometry(g);
        top_cells.push_back(&c);
    }
    rtcCommitScene(scene);
    // Cells out of use for a while are freed (the robot has gone on).
    for (auto it = cells.begin(); it != cells.end();) {
      if (rebuilds - it->second.last_used > 8) {
        rtcReleaseScene(it->second.scene);
        it = cells.erase(it);
      } else {
        ++it;
      }
    }
  }
};

RayScene::RayScene(const worlds::World& world, double cell_m) : impl_(std::make_unique<Impl>(world, cell_m)) {
  if (!(cell_m >= 1 && cell_m <= 100)) throw std::invalid_argument("RayScene: cell_m must be in [1, 100]");
  Impl& m = *impl_;
  // One thread: builds are then the same on every run, and the other core
  // stays with the tracker.
  m.device = rtcNewDevice("threads=1");
  if (!m.device) throw std::runtime_error("embree: cannot create a device");
  rtcSetDeviceErrorFunction(m.device, AbortOnError, nullptr);
  const auto& names = world.asset_names();
  const auto builtin = worlds::BuiltinAssets();
  const size_t n = names.size();
  m.asset_mesh.assign(n, {});
  m.asset_kind.assign(n, HitKind::kObstacle);
  m.asset_loaded.assign(n, 0);
  std::vector<char> used(n, 0);
  for (const auto& in : world.instances()) used[in.asset] = 1;
  const std::string dir = BuiltinMeshDirectory();
  for (size_t a = 0; a < n; ++a) {
    const bool is_builtin = a < builtin.size();
    if (is_builtin) m.asset_kind[a] = KindOf(builtin[a].asset_class);
    if (!used[a]) continue;
    m.asset_mesh[a] = LoadMesh(is_builtin ? dir + "/" + names[a] + ".obj" : names[a]);
    m.asset_loaded[a] = 1;
  }
  const auto& instances = world.instances();
  for (size_t i = 0; i < instances.size(); ++i) {
    const auto& in = instances[i];
    if (!m.asset_loaded[in.asset]) continue;
    const Eigen::AlignedBox3f& box = m.asset_mesh[in.asset].bounds;
    const double r = std::max(box.min().head<2>().norm(), box.max().head<2>().norm()) * in.scale.head<2>().maxCoeff();
    const int cx = static_cast<int>(std::floor(in.position.x() / cell_m));
    const int cy = static_cast<int>(std::floor(in.position.y() / cell_m));
    const double out = std::max({cx * cell_m - (in.position.x() - r), in.position.x() + r - (cx + 1) * cell_m,
                                 cy * cell_m - (in.position.y() - r), in.position.y() + r - (cy + 1) * cell_m, 0.0});
    const std::int64_t key = Impl::Key(cx, cy);
    m.instances_in_cell[key].push_back(static_cast<int>(i));
    m.overhang[key] = std::max(m.overhang[key], out);
    m.overhang_max = std::max(m.overhang_max, out);
  }
}

RayScene::~RayScene() {
  if (!impl_) return;
  if (impl_->scene) rtcReleaseScene(impl_->scene);
  for (auto& [key, c] : impl_->cells) rtcReleaseScene(c.scene);
  if (impl_->device) rtcReleaseDevice(impl_->device);
}

void RayScene::Prepare(const Eigen::Vector3d& centre, double radius) {
  Impl& m = *impl_;
  if (!(radius >= 0 && radius <= 200)) throw std::invalid_argument("RayScene: radius must be in [0, 200] m");
  const std::vector<std::int64_t> need = m.CellsNear(centre, radius);
  if (m.scene && std::includes(m.top_keys.begin(), m.top_keys.end(), need.begin(), need.end())) return;
  // A metre of slack, so that the next few scans do not re-form it.
  m.Rebuild(m.CellsNear(centre, radius + 1.0), centre);
}

RayHit RayScene::Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_min, double t_max) const {
  const Impl& m = *impl_;
  RayHit out;
  out.range = std::numeric_limits<float>::infinity();
  if (!m.scene) return out;
  const Eigen::Vector3f o = (origin - m.top_origin).cast<float>();
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray.org_x = o.x();
  rh.ray.org_y = o.y();
  rh.ray.org_z = o.z();
  rh.ray.dir_x = Component(dir.x());
  rh.ray.dir_y = Component(dir.y());
  rh.ray.dir_z = Component(dir.z());
  rh.ray.tnear = static_cast<float>(t_min);
  rh.ray.tfar = static_cast<float>(t_max);
  rh.ray.time = 0;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(m.scene, &context, &rh);
  m.Decode(rh.hit.geomID, rh.hit.instID[0], rh.hit.primID, rh.ray.tfar,
           Eigen::Vector3f(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z), dir, &out);
  return out;
}

void RayScene::Cast(const std::vector<Ray>& rays, std::vector<RayHit>& hits) const {
  const Impl& m = *impl_;
  hits.assign(rays.size(), RayHit{});
  for (RayHit& h : hits) h.range = std::numeric_limits<float>::infinity();
  if (!m.scene) return;
  // 16 rays a packet (AVX-512): a SICK scan in 202 us on the dense meadow,
  // against 250 us in packets of 8 and 349 us one ray at a time.
  constexpr size_t kWidth = 16;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  // Rays first .. first + n - 1 (n <= 16) into a packet, the rest of it invalid.
  alignas(64) int valid[kWidth];
  auto fill = [&](RTCRay16& r, size_t first, size_t n) {
    for (size_t k = 0; k < kWidth; ++k) {
      valid[k] = k < n ? -1 : 0;
      const Ray& ray = rays[first + std::min(k, n - 1)];
      const Eigen::Vector3f o = (ray.origin - m.top_origin).cast<float>();
      r.org_x[k] = o.x();
      r.org_y[k] = o.y();
      r.org_z[k] = o.z();
      r.dir_x[k] = Component(ray.dir.x());
      r.dir_y[k] = Component(ray.dir.y());
      r.dir_z[k] = Component(ray.dir.z());
      r.tnear[k] = static_cast<float>(ray.t_min);
      r.tfar[k] = static_cast<float>(ray.t_max);
      r.time[k] = 0;
      r.mask[k] = 0xFFFFFFFFu;
      r.id[k] = static_cast<unsigned>(k);
      r.flags[k] = 0;
    }
  };
  for (size_t first = 0; first < rays.size(); first += kWidth) {
    const size_t n = std::min(kWidth, rays.size() - first);
    alignas(64) RTCRayHit16 rh;
    fill(rh.ray, first, n);
    for (size_t k = 0; k < kWidth; ++k) {
      rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect16(valid, m.scene, &context, &rh);
    for (size_t k = 0; k < n; ++k) {
      const size_t i = first + k;
      m.Decode(rh.hit.geomID[k], rh.hit.instID[0][k], rh.hit.primID[k], rh.ray.tfar[k],
               Eigen::Vector3f(rh.hit.Ng_x[k], rh.hit.Ng_y[k], rh.hit.Ng_z[k]), rays[i].dir, &hits[i]);
    }
  }
}

int RayScene::rebuilds() const { return impl_->rebuilds; }
int RayScene::cells_in_window() const { return static_cast<int>(impl_->top_cells.size()); }
long RayScene::triangles_in_window() const {
  long n = 0;
  for (const auto* c : impl_->top_cells) n += c->triangles;
  return n;
}

}  // namespace trail::sensors
