// Contact between body parts (head-chest, arms-torso, thighs-abdomen, hands-thighs, ...): skin
// nodes of one segment against the convex hull of another segment's skin, with the skin's
// penalty law (penalty.hpp).
//
// GEOMETRY. Each segment that takes part gets a convex hull, built once in its body frame from
// the skin nodes it carries most (largest attachment weight), as a list of vertices and outward
// face planes. A pair (A, B) lets A's nodes press into B's hull: a node inside the hull has the
// depth of its shallowest face (the smallest distance to a face plane) and is pushed out along
// that face's normal (exact for a convex polytope). Nodes of A that already lie inside B's hull
// in the reference posture are left out of the pair: they mark where the hull overstates B (a
// convex hull fills the hollows of the real surface, e.g. the armpit).
//
// PHASES (cost grows with the pairs that are close, not with all pairs):
//   broad  bounding spheres of the hulls at the current state (A's grown by the pair's sweep
//          margin, InternalContact::sweep_margin: a bound of how far A's nodes, blends of
//          several bodies' motions, have drifted off their A-fixed positions), tested per pair;
//   mid    the hulls' boxes (each hull's axis-aligned box in its body frame, an oriented box in
//          base coordinates, which contains the hull; A's swept by the margin): a pair whose
//          boxes are apart is done. The separating-axis test on the two boxes settles most pairs
//          (apart by more than the margin, or intersecting); libccd's GJK (ccdGJKIntersect) on
//          the box swept by the margin decides the rest (within the margin along every axis, apart
//          along one). The box's support point
//          is O(1), where the hull's would cost a pass over its vertices per GJK iteration
//          (measured: the whole mid phase on the hulls cost more than the articulated-body
//          dynamics, build/bin/hbm_bench_contact);
//   narrow per node of A in B's grown box and not in a cell (ConvexHull::cells) outside by more
//          than the margin: the face-plane test over its cell's candidate planes (exact).
// The margin bounds every node's drift, so the phases skip only nodes out of contact: the result
// is that of testing every node of A against B's hull.
// Adjacent segments (parent and child in the kinematic tree) are refused as a pair: their
// surfaces overlap at the joint by construction.
//
// FORCES. As penalty.hpp, on A's node (area, law, damping, friction against B's material point
// under the node); the reaction acts on B at the same point (Newton's third law in its strong
// form: no net force or moment on the pair). The law is the skin's unless the pair has its own
// (the chin on the chest: contact/chin_chest.json, a softer, more dissipative soft-tissue law).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hbm/contact/penalty.hpp"

namespace hbm::contact {

/// A convex hull in a body frame.
struct ConvexHull {
  int body = -1;                              // body index
  std::vector<Vec3> vertices;                 // m, body frame
  std::vector<Eigen::Vector4d> planes;        // (n, -n.p0): unit outward normal and offset, body
                                              // frame; a point x is inside iff n.x + d <= 0 for all
  Vec3 centre = Vec3::Zero();                 // m, body frame: the vertices' mean
  double radius = 0.0;                        // m, the largest vertex distance from the centre
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  // m, body frame: the vertices' box
  /// The narrow phase's grid over the box [lo, hi]: cells[0] x cells[1] x cells[2] cells of
  /// size cell_size (m, body frame), x fastest. With m the plane of largest signed distance at
  /// a cell's centre c and h the cell's half size, plane p is a candidate of the cell if
  /// (s_p - s_m)(c) + |n_p - n_m|.h >= -kCellSlack (|.| componentwise): otherwise plane p lies
  /// below plane m everywhere in the cell and is never the largest there, so the largest over the
  /// candidates is the largest over all planes, exactly. A cell that some plane has wholly
  /// outside (s_p(c) - |n_p|.h > kCellSlack) has no candidates. Cell i's planes (indices into
  /// planes, ascending) are cell_planes[cell_first[i] .. cell_first[i + 1]).
  static constexpr int kMaxCells = 16;        // per axis
  static constexpr double kCellSlack = 1e-9;  // m, covers the rounding of the distances
  Eigen::Vector3i cells = Eigen::Vector3i::Zero();
  Vec3 cell_size = Vec3::Zero();      // m
  Vec3 inv_cell_size = Vec3::Zero();  // 1/m
  std::vector<int> cell_first;
  std::vector<std::uint16_t> cell_planes;
  std::vector<double> cell_outside;  // m, per cell: a lower bound of how far every point of the
                                     // cell lies outside the hull (0: none known)
  /// The cell of x (m, body frame; in [lo, hi], clamped to the grid otherwise).
  int cell_of(const Vec3& x) const {
    int idx[3];
    for (int a = 0; a < 3; ++a) {
      const int i = static_cast<int>((x[a] - lo[a]) * inv_cell_size[a]);
      idx[a] = i < 0 ? 0 : (i >= cells[a] ? cells[a] - 1 : i);
    }
    return idx[0] + cells[0] * (idx[1] + cells[1] * idx[2]);
  }
};

/// Builds the convex hull of points (m, any frame; at least 4 not coplanar). Throws
/// std::invalid_argument naming `what` for degenerate input.
ConvexHull convex_hull(const std::vector<Vec3>& points, int body, const std::string& what);

namespace detail {
/// The mid phase's question, whether the box of hull a (its body-frame box placed by the rotation
/// Ra, body -> base, and the origin oa, m) swept by a sphere of radius margin (m) meets the box of
/// hull b, answered by the separating-axis test where it is sure (kApart: no; kMeet: yes) and
/// left open otherwise (kOpen), and by libccd's GJK. Exposed for the tests.
enum class BoxOverlap { kApart, kMeet, kOpen };
BoxOverlap box_overlap_sat(const ConvexHull& a, const Mat3& Ra, const Vec3& oa, double margin,
                           const ConvexHull& b, const Mat3& Rb, const Vec3& ob);
bool box_overlap_gjk(const ConvexHull& a, const Mat3& Ra, const Vec3& oa, double margin,
                     const ConvexHull& b, const Mat3& Rb, const Vec3& ob);
}  // namespace detail

/// One listed pair: A's nodes against B's hull.
struct InternalPair {
  std::string name;               // e.g. "head-chest"
  int body_a = -1;                // the body whose nodes press
  int body_b = -1;                // the body whose hull is pressed
  std::vector<int> nodes;         // node ids (NodeSet) of A that take part
  std::vector<double> local_soa;  // m, those nodes in A's body frame at the reference
                                  // configuration, as three runs x..., y..., z... (a prefilter:
                                  // a node whose A-fixed position lies outside B's box grown by
                                  // its drift bound is not evaluated; the loop vectorises)
  int law = 0;                    // index of its law in InternalContact::laws() (0: the default)
  /// Node j of `nodes` in A's body frame at the reference configuration (m), from local_soa.
  Vec3 local_a(size_t j) const {
    const size_t n = nodes.size();
    return {local_soa[j], local_soa[n + j], local_soa[2 * n + j]};
  }
  /// One body other than A that carries some of A's side's nodes. With H the change since q0 of
  /// the body's placement relative to A (A's frame), b_k a node's position as this body carries
  /// it at q0 (A's frame), w_k its weight and c a fixed point, the node drifts off its A-fixed
  /// position by at most
  ///   sum over its carriers of w_k |(H - I) b_k| <= w_k |b_k - c| 2 sin(theta_H / 2) + w_k |H c -
  ///   c|
  /// (the A-fixed position is the blend at q0, and A's own share does not drift).
  /// The carriers are those of all nodes of A's side (the pair's and those left out), so pairs
  /// with the same A have the same carriers, and one evaluation of their motion serves them all.
  struct Carrier {
    int body = -1;                     // body index, not body_a
    Mat3 R0 = Mat3::Identity();        // rotation, the body's frame -> A's, at q0
    Vec3 centre = Vec3::Zero();        // m, A's frame at q0: c, the joint with A for a parent or a
                                       // child of A, the mean of the b_k otherwise
    Vec3 centre_local = Vec3::Zero();  // m, the body's frame: c as the body carries it at q0
    double reach = 0.0;                // m, max over A's side's nodes of w_k |b_k - c|
    double weight = 0.0;               // 1, max over A's side's nodes of w_k
  };
  std::vector<Carrier> carriers;
  /// A node's share of a carrier's bound (the terms above).
  struct DriftTerm {
    int carrier = 0;      // index into carriers
    double reach = 0.0;   // m, w_k |b_k - c|
    double weight = 0.0;  // 1, w_k
  };
  std::vector<DriftTerm> drift;  // node j's terms: drift[drift_first[j] .. drift_first[j + 1])
  std::vector<int> drift_first;  // (nodes + 1) offsets
  std::vector<int> drift_front;  // the nodes whose bound can be the pair's largest: no other
                                 // node's terms are all at least as large (positions j)
};

/// Largest penetration per node of each pair (for the unloading curve).
struct InternalState {
  std::vector<ContactHistory> pairs;  // one per pair, nodes of the pair
  bool operator==(const InternalState&) const = default;
};

/// Per-evaluation counters, for the benchmark and the tests.
struct InternalStats {
  int pairs_broad = 0;  // pairs whose boxes overlap
  int pairs_mid = 0;    // pairs whose boxes intersect (A's swept by the margin; a pair of at
                        // most 64 nodes whose boxes the separating axes leave open counts too)
  int pairs_gjk = 0;    // of the pairs_broad, those the separating-axis test left to GJK
  int nodes_tested = 0;
  int nodes_active = 0;
};

class InternalContact {
 public:
  /// `nodes` must outlive this object. `pairs` by body name ("head", "ribcage"), checked against
  /// `model`: unknown, identical or adjacent bodies throw std::invalid_argument naming the pair.
  /// A side may be a group "first+second+...": its hull (or its pressing nodes) is made of the
  /// nodes carried most by any body of the group, the hull in the first body's frame, carried by
  /// it and taking the reaction (e.g. "ribcage+T1+...+T12": the ribcage carries no skin itself).
  /// The pair is named by the first bodies ("head-ribcage"); every body of one side is checked
  /// against every body of the other; a body that carries the hull in several pairs must be
  /// given with the same group each time.
  /// `q0`: the reference configuration, to leave out the nodes inside the other hull at start.
  /// `law`: every pair's law, unless `pair_laws` names the pair ("head-ribcage") with its own;
  /// a name that is no pair's throws std::invalid_argument naming it.
  InternalContact(const Model& model, const NodeSet& nodes,
                  const std::vector<std::pair<std::string, std::string>>& pairs, ContactLaw law,
                  const Eigen::VectorXd& q0,
                  const std::vector<std::pair<std::string, ContactLaw>>& pair_laws = {});

  const std::vector<InternalPair>& pairs() const { return pairs_; }
  const std::vector<ContactLaw>& laws() const { return laws_; }    // [0]: the default law
  const std::vector<ConvexHull>& hulls() const { return hulls_; }  // per body (empty: none)
  InternalState initial_state() const;

  /// m: the sweep margin of pair i at the state of `data` (after forward_kinematics), the largest
  /// of its nodes' bounds of how far each lies from its A-fixed position (InternalPair::Carrier);
  /// 0 for nodes carried by A alone.
  double sweep_margin(const Data& data, size_t i) const;

  /// Adds the contact forces to data.f_ext. `data` after forward_kinematics with velocities.
  InternalStats apply(Data& data, const InternalState& state) const;
  void update_history(const Data& data, InternalState& state) const;

 private:
  const NodeSet* nodes_;
  std::vector<InternalPair> pairs_;
  std::vector<ConvexHull> hulls_;  // indexed by body
  std::vector<ContactLaw> laws_;   // [0]: the default law, then the pairs' own (InternalPair::law)
};

/// The default pairs of the human model: head-ribcage (chin on chest), upper arms and forearms
/// against the ribcage and the abdomen (L1..L5 bodies), thighs against the abdomen, hands
/// against the thighs, by the model's body names. The skin is carried by the spine bodies in
/// slices, so the chest is the group "ribcage+T1+...+T12", the abdomen "L3+L1+L2+L4+L5", a hand
/// "left_hand+left_thumb1+...+left_fingers3" (pairs with a body the model lacks are left out).
std::vector<std::pair<std::string, std::string>> default_internal_pairs(const Model& model);

}  // namespace hbm::contact
