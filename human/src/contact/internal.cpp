// Contact between body parts (internal.hpp): the convex hulls, the three phases and the forces.
#include "hbm/contact/internal.hpp"

#include <ccd/ccd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <unordered_set>
#include <utility>

#include "hbm/multibody/algorithms.hpp"

namespace hbm::contact {
using detail::BoxOverlap;
namespace {

// m: nodes of A within this distance outside B's hull (or inside it) in the reference posture are
// left out of the pair (they would touch at once).
constexpr double kExcludeMargin = 2e-3;
// m: added to the sweep margin's bound (InternalPair::Carrier), covering the rounding of the
// positions it bounds the distance of.
constexpr double kMarginSlack = 1e-9;
// libccd's GJK iterations (it converges in a few dozen on hulls of a few hundred vertices).
constexpr unsigned long kGjkIterations = 500;

// ---------------------------------------------------------------------------------------------
// Convex hull: incremental (Barber, Dobkin & Huhdanpaa 1996 without the outside sets), points
// taken farthest from the start tetrahedron first, with a distance tolerance eps: a point within
// eps of the current hull is inside.

struct Face {
  std::array<int, 3> v{};  // point indices, counter-clockwise seen from outside
  Vec3 n = Vec3::Zero();   // unit outward normal, frame of the points
  double d = 0.0;          // m, offset: n.x + d = signed distance of x to the face plane
  bool alive = true;
};

Face make_face(const std::vector<Vec3>& p, int a, int b, int c) {
  Face f;
  f.v = {a, b, c};
  const Vec3 cr = (p[static_cast<size_t>(b)] - p[static_cast<size_t>(a)])
                      .cross(p[static_cast<size_t>(c)] - p[static_cast<size_t>(a)]);
  f.n = cr.normalized();
  f.d = -f.n.dot(p[static_cast<size_t>(a)]);
  return f;
}

std::uint64_t edge_key(int a, int b) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32U) |
         static_cast<std::uint32_t>(b);
}

// ---------------------------------------------------------------------------------------------
// The phases.

// A hull at the current state: its body's placement (no vertex is transformed: the support
// function turns the direction into the body frame instead).
struct Posed {
  const ConvexHull* hull = nullptr;
  Mat3 R = Mat3::Identity();   // rotation body -> base
  Vec3 o = Vec3::Zero();       // m, base coordinates: the body origin
  Vec3 centre = Vec3::Zero();  // m, base coordinates: the hull's centre
};

Posed posed(const ConvexHull& h, const Data& data) {
  const auto b = static_cast<size_t>(h.body);
  return {&h, data.R_base[b], data.p_base[b], data.R_base[b] * h.centre + data.p_base[b]};
}

// What libccd's support function gets: a posed hull swept by a sphere.
struct CcdObject {
  const Posed* hull = nullptr;
  double margin = 0.0;  // m, sphere radius
};

// The support point of the hull's box (its body-frame axis-aligned box, which contains the
// hull): O(1), the corner that lies furthest along the direction.
void ccd_support(const void* obj, const ccd_vec3_t* dir, ccd_vec3_t* out) {
  const auto& o = *static_cast<const CcdObject*>(obj);
  const Vec3 d(dir->v[0], dir->v[1], dir->v[2]);
  const Vec3 dl = o.hull->R.transpose() * d;  // the direction in the body frame
  const ConvexHull& h = *o.hull->hull;
  const Vec3 corner(dl.x() >= 0.0 ? h.hi.x() : h.lo.x(), dl.y() >= 0.0 ? h.hi.y() : h.lo.y(),
                    dl.z() >= 0.0 ? h.hi.z() : h.lo.z());
  Vec3 s = o.hull->R * corner + o.hull->o;
  const double nd = d.norm();
  if (o.margin > 0.0 && nd > 0.0) s += (o.margin / nd) * d;
  for (int k = 0; k < 3; ++k) out->v[k] = s[k];
}

void ccd_centre(const void* obj, ccd_vec3_t* c) {
  const auto& o = *static_cast<const CcdObject*>(obj);
  for (int k = 0; k < 3; ++k) c->v[k] = o.hull->centre[k];
}

// Broad phase: the hulls' bounding spheres (A's grown by the margin) overlap.
bool spheres_overlap(const Posed& a, double margin, const Posed& b) {
  const double r = a.hull->radius + margin + b.hull->radius;
  return (a.centre - b.centre).squaredNorm() <= r * r;
}

// Mid phase, first the separating-axis test on the two oriented boxes (Gottschalk, Lin & Manocha
// 1996: the 3 + 3 face normals and the 9 edge cross products), which settles most pairs in
// closed form; GJK decides only the pairs it leaves open. It answers the question GJK answers,
// whether A's box swept by a sphere of radius `margin` meets B's box, where it can be sure:
//   kApart     some axis L separates the boxes' projections by more than margin |L|, so the
//              boxes are further apart than the margin;
//   kMeet      no axis separates the boxes themselves (margin 0): they intersect (the SAT
//              theorem for convex polyhedra);
//   kOpen      neither: the boxes are within the margin of each other along every axis but
//              apart along one (GJK on the rounded box decides).
// Same answers as GJK alone, at a few tens of flops per pair.
BoxOverlap boxes_overlap(const Posed& a, double margin, const Posed& b) {
  const ConvexHull& ha = *a.hull;
  const ConvexHull& hb = *b.hull;
  const Vec3 ea = 0.5 * (ha.hi - ha.lo), eb = 0.5 * (hb.hi - hb.lo);  // m, half extents
  // B's frame: A's axes C (columns), the centres' offset t (m).
  const Mat3 C = b.R.transpose() * a.R;
  const Vec3 t =
      b.R.transpose() * (a.R * (0.5 * (ha.lo + ha.hi)) + a.o - b.o) - 0.5 * (hb.lo + hb.hi);
  Mat3 Ca = C.cwiseAbs();
  bool apart_without_margin = false;
  // The projection test on one axis: gap = |L.t| - ra - rb against the margin |L|.
  const auto axis = [&](double lt, double ra, double rb, double length) {
    const double gap = std::abs(lt) - ra - rb;
    if (gap > margin * length) return true;
    if (gap > 0.0) apart_without_margin = true;
    return false;
  };
  // B's face normals.
  for (int i = 0; i < 3; ++i)
    if (axis(t[i], Ca.row(i).dot(ea), eb[i], 1.0)) return BoxOverlap::kApart;
  // A's face normals.
  for (int j = 0; j < 3; ++j)
    if (axis(C.col(j).dot(t), ea[j], Ca.col(j).dot(eb), 1.0)) return BoxOverlap::kApart;
  // The edge cross products B_i x A_j (in B's frame), skipped where the edges are parallel
  // (the face normals then cover them).
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double length = std::sqrt(std::max(0.0, 1.0 - C(i, j) * C(i, j)));
      if (length < 1e-9) continue;
      const double lt = t[i2] * C(i1, j) - t[i1] * C(i2, j);
      const double ra = ea[j1] * Ca(i, j2) + ea[j2] * Ca(i, j1);
      const double rb = eb[i1] * Ca(i2, j) + eb[i2] * Ca(i1, j);
      if (axis(lt, ra, rb, length)) return BoxOverlap::kApart;
    }
  }
  return apart_without_margin ? BoxOverlap::kOpen : BoxOverlap::kMeet;
}

// GJK (libccd) on the same question: A's box swept by the margin meets B's box.
bool boxes_meet_gjk(const Posed& a, double margin, const Posed& b) {
  ccd_t ccd;
  CCD_INIT(&ccd);
  ccd.support1 = ccd_support;
  ccd.support2 = ccd_support;
  ccd.center1 = ccd_centre;
  ccd.center2 = ccd_centre;
  ccd.max_iterations = kGjkIterations;
  const CcdObject oa{&a, margin};
  const CcdObject ob{&b, 0.0};
  return ccdGJKIntersect(&oa, &ob, &ccd) != 0;
}

// x (m, the hull's body frame) inside the hull's box.
bool in_box(const Vec3& x, const ConvexHull& h) {
  return (x.array() >= h.lo.array()).all() && (x.array() <= h.hi.array()).all();
}

// The largest signed plane distance of x (m, hull frame) over the hull's faces, and that face:
// x is inside iff the result is <= 0; its depth is then minus the result.
double max_plane_distance(const ConvexHull& h, const Vec3& x, int& face) {
  double smax = -std::numeric_limits<double>::infinity();
  face = -1;
  for (size_t i = 0; i < h.planes.size(); ++i) {
    const Eigen::Vector4d& pl = h.planes[i];
    const double s = pl.head<3>().dot(x) + pl[3];
    if (s > smax) {
      smax = s;
      face = static_cast<int>(i);
    }
  }
  return smax;
}

// The same for the narrow phase, which only needs the depth of a point inside (x in the hull's
// box): returns false as soon as a face has x outside. Only the candidate planes of x's cell
// (ConvexHull::cell_planes) are tried: the largest distance over them is the largest over all
// planes, with the same arithmetic and the same choice (the first of the largest), so the result
// is max_plane_distance's, bit for bit.
bool inside_depth(const ConvexHull& h, const Vec3& x, double& depth, int& face) {
  const auto c = static_cast<size_t>(h.cell_of(x));
  const std::uint16_t* it = h.cell_planes.data() + h.cell_first[c];
  const std::uint16_t* const end = h.cell_planes.data() + h.cell_first[c + 1];
  if (it == end) return false;  // the cell lies wholly outside
  double smax = -std::numeric_limits<double>::infinity();
  for (; it != end; ++it) {
    const Eigen::Vector4d& pl = h.planes[*it];
    const double s = pl[0] * x[0] + pl[1] * x[1] + pl[2] * x[2] + pl[3];
    if (s > 0.0) return false;
    if (s > smax) {
      smax = s;
      face = *it;
    }
  }
  depth = -smax;
  return true;
}

// The sweep margins of a pair at the state of data (InternalPair::Carrier): A's hull is swept by
// a sphere of the largest node's bound in the broad and mid phases, and each node's A-fixed
// position is tested against B's box grown by its own. A node carried by several bodies is a
// blend of their motions, so once the joints bend it drifts off A's rigid hull; the bounds keep
// the phases conservative (they only skip work, never contacts).
constexpr size_t kMaxCarriers = 64;
// The narrow phase's prefilter takes a pair's nodes this many at a time.
constexpr size_t kPrefilterChunk = 64;
struct Drift {
  size_t n = 0;
  double chord[kMaxCarriers];  // per carrier: 2 sin(theta_H / 2)
  double shift[kMaxCarriers];  // m, per carrier: |H c - c|
  double loose = 0.0;          // m, sum over the carriers of chord reach + shift weight: bounds
                               // every node's drift (a first test before the nodes' own bounds)
};

Drift drift_of(const InternalPair& pr, const Data& data) {
  Drift d;
  d.n = pr.carriers.size();
  if (d.n == 0) return d;
  const auto a = static_cast<size_t>(pr.body_a);
  const Mat3& Ra = data.R_base[a];
  const Vec3& oa = data.p_base[a];
  d.loose = kMarginSlack;
  for (size_t k = 0; k < d.n; ++k) {
    const InternalPair::Carrier& c = pr.carriers[k];
    const auto i = static_cast<size_t>(c.body);
    const Mat3& Ri = data.R_base[i];
    // H = G G0^-1 (A's frame), G = Ra^T Ri the body's rotation relative to A now, G0 = R0 at q0:
    // trace(H) = sum_jk G_jk R0_jk, and 2 sin(theta/2) = sqrt(2 - 2 cos theta) = sqrt(3 -
    // trace H).
    double tr = 0.0;
    for (int j = 0; j < 3; ++j)
      for (int l = 0; l < 3; ++l) tr += Ra.col(j).dot(Ri.col(l)) * c.R0(j, l);
    d.chord[k] = std::sqrt(std::max(0.0, 3.0 - tr));
    // H c - c in base coordinates: the body's c now, less A's c now.
    d.shift[k] = (Ri * c.centre_local + data.p_base[i] - (Ra * c.centre + oa)).norm();
    d.loose += d.chord[k] * c.reach + d.shift[k] * c.weight;
  }
  return d;
}

// m: node j's bound of its drift.
double node_drift(const InternalPair& pr, const Drift& d, size_t j) {
  double m = kMarginSlack;
  const InternalPair::DriftTerm* it = pr.drift.data() + pr.drift_first[j];
  const InternalPair::DriftTerm* const end = pr.drift.data() + pr.drift_first[j + 1];
  for (; it != end; ++it) {
    const auto c = static_cast<size_t>(it->carrier);
    m += it->reach * d.chord[c] + it->weight * d.shift[c];
  }
  return m;
}

// m: the pair's sweep margin, the largest of its nodes' bounds (0 if no node drifts).
double pair_margin(const InternalPair& pr, const Drift& d) {
  if (d.n == 0) return 0.0;
  double m = 0.0;
  for (int j : pr.drift_front) m = std::max(m, node_drift(pr, d, static_cast<size_t>(j)));
  return m;
}

// One node of a pair in contact with B's hull.
struct NodeContact {
  int index = -1;              // position in the pair's node list
  int node = -1;               // node id (NodeSet)
  double depth = 0.0;          // m, > 0
  Vec3 p = Vec3::Zero();       // m, base coordinates: the node
  Vec3 x = Vec3::Zero();       // m, B's frame: the node
  Vec3 normal = Vec3::Zero();  // unit, base coordinates: B's outward face normal
};

// Runs the broad, mid and narrow phases of pair `pr` and calls f(NodeContact) for each node of A
// inside B's hull (and not deeper than max_depth). Counts into `stats`.
template <class F>
void for_each_contact(const NodeSet& nodes, const InternalPair& pr,
                      const std::vector<ConvexHull>& hulls, const Data& data, const Drift& drift,
                      double max_depth, InternalStats& stats, F&& f) {
  const ConvexHull& ha = hulls[static_cast<size_t>(pr.body_a)];
  const ConvexHull& hb = hulls[static_cast<size_t>(pr.body_b)];
  const Posed pa = posed(ha, data);
  const Posed pb = posed(hb, data);
  if (!spheres_overlap(pa, drift.loose, pb)) return;
  const double margin = pair_margin(pr, drift);
  if (!spheres_overlap(pa, margin, pb)) return;
  ++stats.pairs_broad;

  const BoxOverlap overlap = boxes_overlap(pa, margin, pb);
  if (overlap == BoxOverlap::kApart) return;
  // Left open by the separating axes, GJK decides, unless the pair has at most one prefilter
  // chunk of nodes: their prefilter costs less than GJK (an arm's pair, tens of nodes).
  if (overlap == BoxOverlap::kOpen && pr.nodes.size() > kPrefilterChunk) {
    ++stats.pairs_gjk;
    if (!boxes_meet_gjk(pa, margin, pb)) return;
  }
  ++stats.pairs_mid;

  const auto b = static_cast<size_t>(pr.body_b);
  const Mat3& R = data.R_base[b];
  const Vec3& o = data.p_base[b];
  // A's frame into B's: y_B = M x_A + t.
  const Mat3 M = R.transpose() * pa.R;
  const Vec3 t = R.transpose() * (pa.o - o);
  const Vec3& lo = hb.lo;
  const Vec3& hi = hb.hi;
  const bool packed = nodes.packed();
  const size_t n = pr.nodes.size();
  const double* lx = pr.local_soa.data();
  const double* ly = lx + n;
  const double* lz = ly + n;
  // The prefilter a chunk at a time: first whether each node's A-fixed position falls in B's
  // box grown by the node's drift bound (no branches, vectorisable), then the nodes that do.
  constexpr size_t kChunk = kPrefilterChunk;
  const double m00 = M(0, 0), m01 = M(0, 1), m02 = M(0, 2), m10 = M(1, 0), m11 = M(1, 1),
               m12 = M(1, 2), m20 = M(2, 0), m21 = M(2, 1), m22 = M(2, 2);
  const double t0 = t[0], t1 = t[1], t2 = t[2];
  const double lo0 = lo[0], lo1 = lo[1], lo2 = lo[2], hi0 = hi[0], hi1 = hi[1], hi2 = hi[2];
  double near[kChunk];   // m, how far the node's A-fixed position lies outside the box
  double ya[3][kChunk];  // m, B's frame: the nodes' A-fixed positions
  for (size_t j0 = 0; j0 < n; j0 += kChunk) {
    const size_t m = std::min(kChunk, n - j0);
    for (size_t i = 0; i < m; ++i) {
      const double x0 = lx[j0 + i], x1 = ly[j0 + i], x2 = lz[j0 + i];
      const double y0 = m00 * x0 + m01 * x1 + m02 * x2 + t0;
      const double y1 = m10 * x0 + m11 * x1 + m12 * x2 + t1;
      const double y2 = m20 * x0 + m21 * x1 + m22 * x2 + t2;
      ya[0][i] = y0;
      ya[1][i] = y1;
      ya[2][i] = y2;
      // The largest distance outside the box's six faces (<= 0: inside).
      near[i] = std::max(std::max(std::max(lo0 - y0, y0 - hi0), std::max(lo1 - y1, y1 - hi1)),
                         std::max(lo2 - y2, y2 - hi2));
    }
    // The nodes in the box grown by the pair's margin, gathered without a branch per node (which
    // half of them would mispredict); then each against its own bound.
    unsigned char pass[kChunk];
    size_t count = 0;
    for (size_t i = 0; i < m; ++i) {
      pass[count] = static_cast<unsigned char>(i);
      count += near[i] <= margin ? 1 : 0;
    }
    for (size_t c = 0; c < count; ++c) {
      const size_t j = j0 + pass[c];
      const double md = drift.n == 0 ? 0.0 : node_drift(pr, drift, j);  // m, the node's bound
      if (near[pass[c]] > md) continue;
      // The node's A-fixed position is within its drift bound of the node, so a node whose
      // A-fixed position lies in a cell farther outside B's hull than that is outside too.
      const Vec3 y(ya[0][pass[c]], ya[1][pass[c]], ya[2][pass[c]]);
      if (in_box(y, hb) && hb.cell_outside[static_cast<size_t>(hb.cell_of(y))] > md) continue;
      const int k = pr.nodes[j];
      Vec3 p;
      if (packed) {
        // NodeSet::position written out (the call was a tenth of this loop's cost).
        p.setZero();
        for (auto cr = nodes.carriers.begin() + nodes.first[static_cast<size_t>(k)],
                  e = nodes.carriers.begin() + nodes.first[static_cast<size_t>(k) + 1];
             cr != e; ++cr)
          p += cr->weight * point_position(data, cr->body, cr->local);
      } else {
        p = nodes.position(data, k);
      }
      const Vec3 d = p - o;
      Vec3 x;
      for (int a = 0; a < 3; ++a) x[a] = R(0, a) * d[0] + R(1, a) * d[1] + R(2, a) * d[2];
      if (!in_box(x, hb)) continue;
      ++stats.nodes_tested;
      int face = -1;
      double depth = 0.0;
      if (!inside_depth(hb, x, depth, face) || depth <= 0.0 || depth > max_depth) continue;
      ++stats.nodes_active;
      f(NodeContact{static_cast<int>(j), k, depth, p, x,
                    R * hb.planes[static_cast<size_t>(face)].head<3>()});
    }
  }
}

int main_body(const NodeSet::Node& n) {
  int best = -1;
  double w = -1.0;
  for (size_t i = 0; i < n.body.size(); ++i) {
    if (n.weight[i] > w) {
      w = n.weight[i];
      best = n.body[i];
    }
  }
  return best;
}

}  // namespace

namespace detail {

BoxOverlap box_overlap_sat(const ConvexHull& a, const Mat3& Ra, const Vec3& oa, double margin,
                           const ConvexHull& b, const Mat3& Rb, const Vec3& ob) {
  const Posed pa{&a, Ra, oa, Ra * a.centre + oa};
  const Posed pb{&b, Rb, ob, Rb * b.centre + ob};
  return boxes_overlap(pa, margin, pb);
}

bool box_overlap_gjk(const ConvexHull& a, const Mat3& Ra, const Vec3& oa, double margin,
                     const ConvexHull& b, const Mat3& Rb, const Vec3& ob) {
  const Posed pa{&a, Ra, oa, Ra * a.centre + oa};
  const Posed pb{&b, Rb, ob, Rb * b.centre + ob};
  return boxes_meet_gjk(pa, margin, pb);
}

}  // namespace detail

namespace {

// The narrow phase's grid of candidate planes (ConvexHull::cells): cells of equal size along
// each axis, about the box's largest extent over kMaxCells.
void build_cells(ConvexHull& h) {
  if (h.planes.size() > 65535) throw std::invalid_argument("convex hull: too many planes");
  const Vec3 ext = h.hi - h.lo;
  const double edge = std::max(ext.maxCoeff() / ConvexHull::kMaxCells, 1e-6);
  for (int a = 0; a < 3; ++a) {
    h.cells[a] = std::clamp(static_cast<int>(std::ceil(ext[a] / edge)), 1, ConvexHull::kMaxCells);
    h.cell_size[a] = std::max(ext[a], 1e-9) / h.cells[a];
    h.inv_cell_size[a] = 1.0 / h.cell_size[a];
  }
  const Vec3 half = 0.5 * h.cell_size;
  const int n = h.cells.prod();
  h.cell_first.assign(1, 0);
  h.cell_first.reserve(static_cast<size_t>(n) + 1);
  h.cell_planes.clear();
  h.cell_outside.clear();
  std::vector<double> s(h.planes.size());
  for (int k = 0; k < h.cells[2]; ++k) {
    for (int j = 0; j < h.cells[1]; ++j) {
      for (int i = 0; i < h.cells[0]; ++i) {
        const Vec3 c = h.lo + h.cell_size.cwiseProduct(Vec3(i + 0.5, j + 0.5, k + 0.5));
        size_t m = 0;
        double out = 0.0;  // m, the largest smallest distance over the cell of a plane
        for (size_t p = 0; p < h.planes.size(); ++p) {
          const Vec3 np = h.planes[p].head<3>();
          s[p] = np.dot(c) + h.planes[p][3];
          if (s[p] > s[m]) m = p;
          out = std::max(out, s[p] - np.cwiseAbs().dot(half));
        }
        // A plane with the whole cell outside (its smallest distance over the cell > 0).
        const bool outside = out > ConvexHull::kCellSlack;
        h.cell_outside.push_back(outside ? out - ConvexHull::kCellSlack : 0.0);
        if (!outside) {
          const Vec3 nm = h.planes[m].head<3>();
          for (size_t p = 0; p < h.planes.size(); ++p) {
            // Plane p can be the largest somewhere in the cell only if it exceeds plane m
            // somewhere: (s_p - s_m)(c) + max over the cell of (n_p - n_m).(x - c) >= 0.
            const double reach = (h.planes[p].head<3>() - nm).cwiseAbs().dot(half);
            if (p == m || s[p] - s[m] + reach >= -ConvexHull::kCellSlack)
              h.cell_planes.push_back(static_cast<std::uint16_t>(p));
          }
        }
        h.cell_first.push_back(static_cast<int>(h.cell_planes.size()));
      }
    }
  }
}

}  // namespace

ConvexHull convex_hull(const std::vector<Vec3>& points, int body, const std::string& what) {
  const auto fail = [&](const std::string& why) {
    throw std::invalid_argument(what + ": convex hull: " + why);
  };
  const int n = static_cast<int>(points.size());
  if (n < 4) fail("needs at least 4 points, got " + std::to_string(n));
  Vec3 lo = points[0], hi = points[0];
  for (const Vec3& p : points) {
    if (!p.allFinite()) fail("a point is not finite");
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double scale = (hi - lo).norm();
  if (!(scale > 0.0)) fail("all points coincide");
  const double eps = 1e-9 * scale;  // m: coplanarity tolerance
  const auto P = [&](int i) -> const Vec3& { return points[static_cast<size_t>(i)]; };

  // Start tetrahedron: the two extreme points farthest apart, the point farthest from their
  // line, the point farthest from the plane of the three.
  std::array<int, 6> ext{};
  for (int k = 0; k < 3; ++k) {
    int imin = 0, imax = 0;
    for (int i = 1; i < n; ++i) {
      if (P(i)[k] < P(imin)[k]) imin = i;
      if (P(i)[k] > P(imax)[k]) imax = i;
    }
    ext[static_cast<size_t>(2 * k)] = imin;
    ext[static_cast<size_t>(2 * k + 1)] = imax;
  }
  int i0 = ext[0], i1 = ext[1];
  for (int a : ext) {
    for (int b : ext) {
      if ((P(a) - P(b)).squaredNorm() > (P(i0) - P(i1)).squaredNorm()) {
        i0 = a;
        i1 = b;
      }
    }
  }
  const Vec3 u = (P(i1) - P(i0)).normalized();
  int i2 = -1;
  double best = eps;
  for (int i = 0; i < n; ++i) {
    const Vec3 r = P(i) - P(i0);
    const double dist = (r - r.dot(u) * u).norm();
    if (dist > best) {
      best = dist;
      i2 = i;
    }
  }
  if (i2 < 0) fail("the points are collinear (degenerate)");
  const Vec3 nrm = u.cross(P(i2) - P(i0)).normalized();
  int i3 = -1;
  best = eps;
  for (int i = 0; i < n; ++i) {
    const double dist = std::abs(nrm.dot(P(i) - P(i0)));
    if (dist > best) {
      best = dist;
      i3 = i;
    }
  }
  if (i3 < 0) fail("the points are coplanar (degenerate)");

  const Vec3 inner = 0.25 * (P(i0) + P(i1) + P(i2) + P(i3));
  std::vector<Face> faces;
  const auto add_oriented = [&](int a, int b, int c) {
    Face f = make_face(points, a, b, c);
    if (f.n.dot(inner) + f.d > 0.0) f = make_face(points, a, c, b);
    faces.push_back(f);
  };
  add_oriented(i0, i1, i2);
  add_oriented(i0, i1, i3);
  add_oriented(i0, i2, i3);
  add_oriented(i1, i2, i3);

  std::vector<int> order;
  order.reserve(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    if (i != i0 && i != i1 && i != i2 && i != i3) order.push_back(i);
  }
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return (P(a) - inner).squaredNorm() > (P(b) - inner).squaredNorm();
  });

  std::unordered_set<std::uint64_t> edges;
  std::vector<std::pair<int, int>> horizon;
  for (int i : order) {
    const Vec3& p = P(i);
    edges.clear();
    bool visible = false;
    for (Face& f : faces) {
      if (f.n.dot(p) + f.d > eps) {
        visible = true;
        f.alive = false;
        for (int e = 0; e < 3; ++e) {
          edges.insert(
              edge_key(f.v[static_cast<size_t>(e)], f.v[static_cast<size_t>((e + 1) % 3)]));
        }
      }
    }
    if (!visible) continue;
    horizon.clear();
    for (const Face& f : faces) {
      if (f.alive) continue;
      for (int e = 0; e < 3; ++e) {
        const int a = f.v[static_cast<size_t>(e)];
        const int b = f.v[static_cast<size_t>((e + 1) % 3)];
        if (!edges.contains(edge_key(b, a))) horizon.emplace_back(a, b);
      }
    }
    std::erase_if(faces, [](const Face& f) { return !f.alive; });
    for (const auto& [a, b] : horizon) faces.push_back(make_face(points, a, b, i));
  }

  // Checks: a closed surface (every edge once each way), finite unit normals, all points inside.
  edges.clear();
  for (const Face& f : faces) {
    if (!f.n.allFinite()) fail("numerically degenerate face");
    for (int e = 0; e < 3; ++e) {
      edges.insert(edge_key(f.v[static_cast<size_t>(e)], f.v[static_cast<size_t>((e + 1) % 3)]));
    }
  }
  if (edges.size() != 3 * faces.size()) fail("internal error: repeated edge");
  for (const Face& f : faces) {
    for (int e = 0; e < 3; ++e) {
      if (!edges.contains(
              edge_key(f.v[static_cast<size_t>((e + 1) % 3)], f.v[static_cast<size_t>(e)]))) {
        fail("internal error: the surface is not closed");
      }
    }
  }
  for (const Vec3& p : points) {
    for (const Face& f : faces) {
      if (f.n.dot(p) + f.d > 100.0 * eps) fail("internal error: a point lies outside");
    }
  }

  ConvexHull h;
  h.body = body;
  std::vector<int> used;
  for (const Face& f : faces) used.insert(used.end(), f.v.begin(), f.v.end());
  std::sort(used.begin(), used.end());
  used.erase(std::unique(used.begin(), used.end()), used.end());
  h.vertices.reserve(used.size());
  for (int i : used) h.vertices.push_back(P(i));
  // One plane per supporting plane: coplanar triangles share one.
  for (const Face& f : faces) {
    const bool known = std::any_of(h.planes.begin(), h.planes.end(), [&](const Eigen::Vector4d& q) {
      return q.head<3>().dot(f.n) > 1.0 - 1e-12 && std::abs(q[3] - f.d) <= eps;
    });
    if (!known) h.planes.emplace_back(f.n.x(), f.n.y(), f.n.z(), f.d);
  }
  h.lo = h.hi = h.vertices.front();
  for (const Vec3& v : h.vertices) {
    h.centre += v;
    h.lo = h.lo.cwiseMin(v);
    h.hi = h.hi.cwiseMax(v);
  }
  h.centre /= static_cast<double>(h.vertices.size());
  for (const Vec3& v : h.vertices) h.radius = std::max(h.radius, (v - h.centre).norm());
  build_cells(h);
  return h;
}

InternalContact::InternalContact(const Model& model, const NodeSet& nodes,
                                 const std::vector<std::pair<std::string, std::string>>& pairs,
                                 ContactLaw law, const Eigen::VectorXd& q0,
                                 const std::vector<std::pair<std::string, ContactLaw>>& pair_laws)
    : nodes_(&nodes) {
  law.validate("internal contact");
  laws_.push_back(std::move(law));
  check_configuration(model, q0);
  const int nb = model.nbodies;

  // Each node's main body (largest weight), checked against the model.
  std::vector<int> main(static_cast<size_t>(nodes.size()), -1);
  for (int k = 0; k < nodes.size(); ++k) {
    const NodeSet::Node& nd = nodes.nodes[static_cast<size_t>(k)];
    for (int b : nd.body) {
      if (b < 0 || b >= nb) {
        throw std::invalid_argument("internal contact: node " + std::to_string(k) +
                                    " is carried by body " + std::to_string(b) +
                                    ", which the model does not have");
      }
    }
    main[static_cast<size_t>(k)] = main_body(nd);
  }

  // The pairs, by name: each side one body or a group "first+second+...", whose first body
  // carries the hull and takes the reaction.
  const auto split = [](const std::string& side) {
    std::vector<std::string> out;
    size_t from = 0;
    while (true) {
      const size_t plus = side.find('+', from);
      out.push_back(side.substr(from, plus == std::string::npos ? std::string::npos : plus - from));
      if (plus == std::string::npos) return out;
      from = plus + 1;
    }
  };
  std::vector<std::vector<int>> groups_a, groups_b;  // per pair: the bodies of each side
  for (const auto& sides : pairs) {
    // (Named copies, not a structured binding: clang before 16 cannot capture one in a lambda.)
    const std::string& side_a = sides.first;
    const std::string& side_b = sides.second;
    const std::vector<std::string> names_a = split(side_a), names_b = split(side_b);
    const std::string name = names_a[0] + "-" + names_b[0];
    const auto fail = [&](const std::string& why) {
      throw std::invalid_argument("internal contact pair " + name + " (" + side_a + " against " +
                                  side_b + "): " + why);
    };
    const auto bodies = [&](const std::vector<std::string>& names) {
      std::vector<int> out;
      for (const std::string& n : names) {
        const auto i = model.find_body(n);
        if (!i) fail("unknown body '" + n + "'");
        out.push_back(*i);
      }
      return out;
    };
    const std::vector<int> a = bodies(names_a), b = bodies(names_b);
    for (int i : a) {
      for (int j : b) {
        const std::string ni = model.body_name[static_cast<size_t>(i)];
        const std::string nj = model.body_name[static_cast<size_t>(j)];
        if (i == j) fail("body " + ni + " against itself");
        if (model.parent[static_cast<size_t>(i)] == j ||
            model.parent[static_cast<size_t>(j)] == i) {
          fail("adjacent bodies " + ni + " and " + nj + " (parent and child)");
        }
      }
    }
    InternalPair p;
    p.name = name;
    p.body_a = a[0];
    p.body_b = b[0];
    pairs_.push_back(std::move(p));
    groups_a.push_back(a);
    groups_b.push_back(b);
  }

  // The hulls of the bodies in the pairs, from their groups' nodes at q0 in their body frames.
  Data data(model);
  forward_kinematics(model, data, q0);
  std::vector<Vec3> pos(static_cast<size_t>(nodes.size()));
  for (int k = 0; k < nodes.size(); ++k) pos[static_cast<size_t>(k)] = nodes.position(data, k);
  const auto in = [](const std::vector<int>& g, int body) {
    return std::find(g.begin(), g.end(), body) != g.end();
  };
  hulls_.assign(static_cast<size_t>(nb), ConvexHull{});
  std::vector<std::vector<int>> hull_group(static_cast<size_t>(nb));
  for (size_t i = 0; i < pairs_.size(); ++i) {
    for (const std::vector<int>* g : {&groups_a[i], &groups_b[i]}) {
      const int body = g->front();
      ConvexHull& h = hulls_[static_cast<size_t>(body)];
      std::vector<int> sorted = *g;
      std::sort(sorted.begin(), sorted.end());
      if (h.body >= 0) {
        if (hull_group[static_cast<size_t>(body)] != sorted) {
          throw std::invalid_argument("internal contact pair " + pairs_[i].name + ": body " +
                                      model.body_name[static_cast<size_t>(body)] +
                                      " is given with other bodies than in an earlier pair");
        }
        continue;
      }
      hull_group[static_cast<size_t>(body)] = sorted;
      const Mat3& R = data.R_base[static_cast<size_t>(body)];
      const Vec3& o = data.p_base[static_cast<size_t>(body)];
      std::vector<Vec3> local;
      for (int k = 0; k < nodes.size(); ++k) {
        if (in(*g, main[static_cast<size_t>(k)])) {
          local.push_back(R.transpose() * (pos[static_cast<size_t>(k)] - o));
        }
      }
      h = convex_hull(local, body,
                      "internal contact pair " + pairs_[i].name + ": the nodes of body " +
                          model.body_name[static_cast<size_t>(body)] +
                          (g->size() > 1 ? " and its group" : ""));
    }
  }

  // A's nodes, less those already inside B's hull (within the margin) at q0.
  for (size_t i = 0; i < pairs_.size(); ++i) {
    InternalPair& p = pairs_[i];
    const ConvexHull& hb = hulls_[static_cast<size_t>(p.body_b)];
    const Mat3& R = data.R_base[static_cast<size_t>(p.body_b)];
    const Vec3& o = data.p_base[static_cast<size_t>(p.body_b)];
    std::vector<Vec3> local_a;  // m, the pair's nodes in A's frame at q0 (into p.local_soa)
    for (int k = 0; k < nodes.size(); ++k) {
      if (!in(groups_a[i], main[static_cast<size_t>(k)])) continue;
      int face = -1;
      const Vec3 x = R.transpose() * (pos[static_cast<size_t>(k)] - o);
      if (max_plane_distance(hb, x, face) <= kExcludeMargin) continue;
      p.nodes.push_back(k);
      const auto a = static_cast<size_t>(p.body_a);
      local_a.push_back(data.R_base[a].transpose() *
                        (pos[static_cast<size_t>(k)] - data.p_base[a]));
    }
    // The sweep margin's terms: each body other than A that carries some node of A's side.
    const auto a = static_cast<size_t>(p.body_a);
    const Mat3& Ra = data.R_base[a];
    const Vec3& oa = data.p_base[a];
    std::vector<int> side;  // A's side's nodes
    for (int k = 0; k < nodes.size(); ++k)
      if (in(groups_a[i], main[static_cast<size_t>(k)])) side.push_back(k);
    std::vector<int> bodies;
    for (int k : side)
      for (int b : nodes.nodes[static_cast<size_t>(k)].body)
        if (b != p.body_a && std::find(bodies.begin(), bodies.end(), b) == bodies.end())
          bodies.push_back(b);
    std::sort(bodies.begin(), bodies.end());
    for (int b : bodies) {
      InternalPair::Carrier c;
      c.body = b;
      const auto bi = static_cast<size_t>(b);
      c.R0 = Ra.transpose() * data.R_base[bi];
      const Vec3 t0 = Ra.transpose() * (data.p_base[bi] - oa);  // the body's origin, A's frame
      // b_k and w_k of the nodes this body carries.
      std::vector<std::pair<Vec3, double>> carried;
      for (int k : side) {
        const NodeSet::Node& nd = nodes.nodes[static_cast<size_t>(k)];
        for (size_t j = 0; j < nd.body.size(); ++j)
          if (nd.body[j] == b) carried.emplace_back(c.R0 * nd.local[j] + t0, nd.weight[j]);
      }
      // c: where the relative motion moves least. The joint between A and an adjacent body
      // (a parent's joint is at A's origin, a child's at its own) moves only as the joint
      // translates; for other bodies the mean of the b_k.
      if (model.parent[bi] == p.body_a) {
        c.centre = t0;
      } else if (model.parent[a] == b) {
        c.centre = Vec3::Zero();
      } else {
        for (const auto& bw : carried) c.centre += bw.first;
        c.centre /= static_cast<double>(carried.size());
      }
      c.centre_local = c.R0.transpose() * (c.centre - t0);
      for (const auto& [bk, wk] : carried) {
        c.reach = std::max(c.reach, wk * (bk - c.centre).norm());
        c.weight = std::max(c.weight, wk);
      }
      p.carriers.push_back(c);
    }
    if (p.carriers.size() > kMaxCarriers) {
      throw std::invalid_argument("internal contact pair " + p.name +
                                  ": its nodes are carried by " +
                                  std::to_string(p.carriers.size()) + " bodies, at most " +
                                  std::to_string(kMaxCarriers) + " are supported");
    }
    // Each node's terms.
    p.drift_first.assign(1, 0);
    for (int k : p.nodes) {
      const NodeSet::Node& nd = nodes.nodes[static_cast<size_t>(k)];
      for (size_t j = 0; j < nd.body.size(); ++j) {
        if (nd.body[j] == p.body_a) continue;
        const auto ci = static_cast<size_t>(
            std::lower_bound(bodies.begin(), bodies.end(), nd.body[j]) - bodies.begin());
        const InternalPair::Carrier& c = p.carriers[ci];
        const Vec3 bk = c.R0 * (nd.local[j] - c.centre_local) + c.centre;
        p.drift.push_back(
            {static_cast<int>(ci), nd.weight[j] * (bk - c.centre).norm(), nd.weight[j]});
      }
      p.drift_first.push_back(static_cast<int>(p.drift.size()));
    }
    // The front: the bound is a sum of nonnegative coefficients times nonnegative motion
    // measures, so a node whose coefficients another node's all reach or exceed is never the
    // largest (of equal ones the first is kept).
    const size_t nc = p.carriers.size(), nn = p.nodes.size();
    std::vector<double> coef(nn * 2 * nc, 0.0);  // node j: (reach, weight) per carrier
    for (size_t j = 0; j < nn; ++j) {
      for (int t = p.drift_first[j]; t < p.drift_first[j + 1]; ++t) {
        const InternalPair::DriftTerm& d = p.drift[static_cast<size_t>(t)];
        coef[j * 2 * nc + 2 * static_cast<size_t>(d.carrier)] += d.reach;
        coef[j * 2 * nc + 2 * static_cast<size_t>(d.carrier) + 1] += d.weight;
      }
    }
    for (size_t j = 0; j < nn; ++j) {
      bool dominated = false;
      for (size_t l = 0; l < nn && !dominated; ++l) {
        if (l == j) continue;
        bool all_ge = true, equal = true;
        for (size_t c = 0; c < 2 * nc && all_ge; ++c) {
          const double x = coef[j * 2 * nc + c], y = coef[l * 2 * nc + c];
          all_ge = y >= x;
          equal = equal && y == x;
        }
        dominated = all_ge && (!equal || l < j);
      }
      if (!dominated) p.drift_front.push_back(static_cast<int>(j));
    }
    const size_t n = local_a.size();
    p.local_soa.assign(3 * n, 0.0);
    for (size_t j = 0; j < n; ++j)
      for (size_t c = 0; c < 3; ++c)
        p.local_soa[c * n + j] = local_a[j][static_cast<Eigen::Index>(c)];
  }

  // The pairs' own laws.
  for (const auto& [name, pl] : pair_laws) {
    InternalPair* hit = nullptr;
    for (InternalPair& p : pairs_)
      if (p.name == name) hit = &p;
    if (!hit) {
      std::string names;
      for (const InternalPair& p : pairs_) names += (names.empty() ? "" : ", ") + p.name;
      throw std::invalid_argument("internal contact: a law for the pair '" + name +
                                  "', which is not one of the pairs (" + names + ")");
    }
    pl.validate("internal contact pair " + name);
    laws_.push_back(pl);
    hit->law = static_cast<int>(laws_.size()) - 1;
  }
}

InternalState InternalContact::initial_state() const {
  InternalState s;
  s.pairs.resize(pairs_.size());
  for (size_t i = 0; i < pairs_.size(); ++i)
    s.pairs[i].max_depth.assign(pairs_[i].nodes.size(), 0.0);
  return s;
}

double InternalContact::sweep_margin(const Data& data, size_t i) const {
  if (i >= pairs_.size()) {
    throw std::invalid_argument("internal contact: pair " + std::to_string(i) + " of " +
                                std::to_string(pairs_.size()));
  }
  return pair_margin(pairs_[i], drift_of(pairs_[i], data));
}

InternalStats InternalContact::apply(Data& data, const InternalState& state) const {
  if (state.pairs.size() != pairs_.size()) {
    throw std::invalid_argument("internal contact: the state has " +
                                std::to_string(state.pairs.size()) + " pairs, expected " +
                                std::to_string(pairs_.size()));
  }
  InternalStats stats;
  Drift drift;  // of the last pair's A: pairs with the same A have the same carriers
  int drift_body = -1;
  for (size_t i = 0; i < pairs_.size(); ++i) {
    const InternalPair& pr = pairs_[i];
    if (pr.body_a != drift_body) {
      drift = drift_of(pr, data);
      drift_body = pr.body_a;
    }
    const std::vector<double>& hist = state.pairs[i].max_depth;
    if (hist.size() != pr.nodes.size()) {
      throw std::invalid_argument("internal contact pair " + pr.name + ": the history has " +
                                  std::to_string(hist.size()) + " nodes, expected " +
                                  std::to_string(pr.nodes.size()));
    }
    const ContactLaw& law = laws_[static_cast<size_t>(pr.law)];
    for_each_contact(
        *nodes_, pr, hulls_, data, drift, law.max_depth, stats, [&](const NodeContact& c) {
          const Vec3 v = nodes_->velocity(data, c.node) - point_velocity(data, pr.body_b, c.x);
          const double vn = v.dot(c.normal);
          const double sigma = law.normal_stress(c.depth, -vn, hist[static_cast<size_t>(c.index)]);
          if (!(sigma > 0.0)) return;
          const double fn = sigma * nodes_->nodes[static_cast<size_t>(c.node)].area;
          Vec3 F = fn * c.normal;
          if (law.friction > 0.0) {
            const Vec3 vt = v - vn * c.normal;
            F -= (law.friction * fn /
                  std::sqrt(vt.squaredNorm() + law.slip_velocity * law.slip_velocity)) *
                 vt;
          }
          nodes_->add_force(data, c.node, F);
          add_point_force(data, pr.body_b, c.x, -F);
        });
  }
  return stats;
}

void InternalContact::update_history(const Data& data, InternalState& state) const {
  if (state.pairs.size() != pairs_.size()) {
    throw std::invalid_argument("internal contact: the state has " +
                                std::to_string(state.pairs.size()) + " pairs, expected " +
                                std::to_string(pairs_.size()));
  }
  InternalStats stats;
  std::vector<double> depth;
  Drift drift;
  int drift_body = -1;
  for (size_t i = 0; i < pairs_.size(); ++i) {
    if (pairs_[i].body_a != drift_body) {
      drift = drift_of(pairs_[i], data);
      drift_body = pairs_[i].body_a;
    }
    std::vector<double>& hist = state.pairs[i].max_depth;
    hist.resize(pairs_[i].nodes.size());
    depth.assign(hist.size(), 0.0);
    for_each_contact(*nodes_, pairs_[i], hulls_, data, drift,
                     laws_[static_cast<size_t>(pairs_[i].law)].max_depth, stats,
                     [&](const NodeContact& c) { depth[static_cast<size_t>(c.index)] = c.depth; });
    for (size_t j = 0; j < hist.size(); ++j)
      hist[j] = depth[j] > 0.0 ? std::max(hist[j], depth[j]) : 0.0;
  }
}

std::vector<std::pair<std::string, std::string>> default_internal_pairs(const Model& model) {
  // The human model's skin (1541 nodes) is carried by the spine bodies in slices a few
  // centimetres high, and the ribcage (welded to T6) carries none: the chest is the ribcage with
  // the nodes of T1..T12, the abdomen L3 with those of L1..L5 (slices too thin for a hull of
  // their own), a hand with its thumb and fingers.
  std::vector<std::pair<std::string, std::string>> out;
  const auto known = [&](const std::string& group) {
    size_t from = 0;
    while (true) {
      const size_t plus = group.find('+', from);
      if (!model.find_body(
              group.substr(from, plus == std::string::npos ? std::string::npos : plus - from))) {
        return false;
      }
      if (plus == std::string::npos) return true;
      from = plus + 1;
    }
  };
  const auto add = [&](const std::string& a, const std::string& b) {
    if (known(a) && known(b)) out.emplace_back(a, b);
  };
  std::string chest = "ribcage";
  for (int i = 1; i <= 12; ++i) chest += "+T" + std::to_string(i);
  // The skin over the front of the chest is carried by the flexible thorax's elements.
  for (const char* e : {"sternum_upper", "sternum_mid", "sternum_lower", "upper_left",
                        "upper_right", "lower_left", "lower_right"})
    chest += std::string("+thorax_") + e;
  const std::string abdomen = "L3+L1+L2+L4+L5";
  add("head", chest);
  for (const std::string side : {"left_", "right_"}) {
    for (const char* limb : {"upper_arm", "forearm"}) {
      add(side + limb, chest);
      add(side + limb, abdomen);
    }
  }
  for (const std::string side : {"left_", "right_"}) add(side + "thigh", abdomen);
  for (const std::string side : {"left_", "right_"}) {
    std::string hand = side + "hand";
    for (const char* digit : {"thumb", "fingers"}) {
      for (int k = 1; k <= 3; ++k) hand += "+" + side + digit + std::to_string(k);
    }
    for (const char* thigh : {"left_thigh", "right_thigh"}) add(hand, thigh);
  }
  return out;
}

}  // namespace hbm::contact
