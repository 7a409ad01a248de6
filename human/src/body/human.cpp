#include "hbm/body/human.hpp"
#include "hbm/body/shape_store.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include "hbm/anthropometry/regressions.hpp"
#include "hbm/body/model_data.hpp"
#include "hbm/multibody/algorithms.hpp"

namespace hbm::body {

namespace {

constexpr const char* kTrunk = "#trunk";  // spine bones: sliced into vertebrae by height
constexpr const char* kNeck = "#neck";    // neck bones: sliced into C7..C1 by height
constexpr double kGirdleWeight = 0.15;    // 1, see build_human (shoulder girdle nodes)
constexpr size_t kCanonNodes = 8;         // see build_human (regions on the canonical shape)
constexpr double kCanonStride = 3.0;      // cells, the same

// The segment a rig bone belongs to. Rig bone names end in .L / .R for the subject's left/right.
std::string segment_of(const std::string& bone) {
  std::string side, base = bone;
  if (bone.size() > 2 && bone[bone.size() - 2] == '.') {
    side = bone.back() == 'L' ? "left_" : "right_";
    base = bone.substr(0, bone.size() - 2);
  }
  auto starts = [&](const char* p) { return base.rfind(p, 0) == 0; };
  if (base == "root" || base == "pelvis") return "pelvis";
  if (starts("spine") || starts("breast")) return kTrunk;
  if (starts("neck")) return kNeck;
  if (side.empty()) return "head";  // head and facial bones
  if (base == "clavicle") return side + "clavicle";
  if (starts("shoulder")) return side + "scapula";
  if (starts("upperarm")) return side + "upper_arm";
  if (starts("lowerarm")) return side + "forearm";
  if (base == "wrist" || starts("metacarpal")) return side + "hand";
  if (starts("finger1-")) return side + "thumb" + base.substr(8, 1);
  if (starts("finger")) return side + "fingers" + base.substr(base.size() - 1);
  if (starts("upperleg")) return side + "thigh";
  if (starts("lowerleg")) return side + "shank";
  if (base == "foot") return side + "foot";
  if (starts("toe")) return side + "toes";
  return "head";  // eyes, ears, jaw and the like carry the .L/.R suffix too
}

// The vertebra (or head) whose height interval contains z, among the spine bodies from index
// lo to hi (inclusive), by the joint heights of the skeleton.
int spine_slot(const Skeleton& sk, double z, int lo, int hi) {
  const auto& names = spine_bodies();
  int slot = lo;
  for (int i = lo; i <= hi; ++i)
    if (sk.joint.at(names[static_cast<size_t>(i)]).z() <= z) slot = i;
  return slot;
}

// Segment of a node or an interior point given its rig region and height. The trunk and neck
// regions of the rig are one column sliced by the heights of the spine joints: below S1/L5 the
// pelvis, then L5 .. C1, each vertebra the slice between its lower and upper joints (the rig's
// own trunk/neck boundary does not follow the vertebrae).
std::string resolve(const Skeleton& sk, const std::string& region, double z) {
  if (region != kTrunk && region != kNeck) return region;
  if (z < sk.joint.at("L5").z()) return "pelvis";
  return spine_bodies()[static_cast<size_t>(spine_slot(sk, z, 0, 23))];  // L5 .. C1
}

// Nearest of a fixed set of points to a query (exact; on equal distances the lowest index), by a
// k-d tree (median splits on the widest axis; leaves of up to 8 points): a query visits the few
// leaves near it, also deep inside the body, far from every point.
class NearestPoint {
 public:
  explicit NearestPoint(const std::vector<Vec3>& pts) : pts_(pts), order_(pts.size()) {
    for (size_t i = 0; i < order_.size(); ++i) order_[i] = i;
    if (!order_.empty()) build(0, order_.size());
  }

  size_t operator()(const Vec3& q) const {
    size_t best = 0;
    double bd = std::numeric_limits<double>::infinity();
    if (!nodes_.empty()) search(0, q, best, bd);
    return best;
  }

  /// The K nearest points to q, nearest first (idx; d2 their squared distances). Needs at
  /// least K points.
  template <size_t K>
  void nearest_k(const Vec3& q, std::array<size_t, K>& idx, std::array<double, K>& d2) const {
    idx.fill(0);
    d2.fill(std::numeric_limits<double>::infinity());
    if (!nodes_.empty()) search_k(0, q, idx, d2);
  }

 private:
  struct Node {
    size_t begin = 0, end = 0;  // the node's points: order_[begin, end)
    int axis = -1;              // -1: a leaf
    double split = 0.0;         // m, the left child holds coordinates <= split
    int left = -1, right = -1;  // children (indices into nodes_)
  };

  int build(size_t begin, size_t end) {
    const int id = static_cast<int>(nodes_.size());
    nodes_.push_back({begin, end});
    if (end - begin <= 8) return id;
    Vec3 lo = pts_[order_[begin]], hi = lo;
    for (size_t i = begin; i < end; ++i) {
      lo = lo.cwiseMin(pts_[order_[i]]);
      hi = hi.cwiseMax(pts_[order_[i]]);
    }
    int axis = 0;
    (hi - lo).maxCoeff(&axis);
    const size_t mid = begin + (end - begin) / 2;
    std::nth_element(order_.begin() + static_cast<std::ptrdiff_t>(begin),
                     order_.begin() + static_cast<std::ptrdiff_t>(mid),
                     order_.begin() + static_cast<std::ptrdiff_t>(end),
                     [&](size_t a, size_t b) { return pts_[a][axis] < pts_[b][axis]; });
    const double split = pts_[order_[mid]][axis];
    const int l = build(begin, mid), r = build(mid, end);
    Node& n = nodes_[static_cast<size_t>(id)];
    n.axis = axis;
    n.split = split;
    n.left = l;
    n.right = r;
    return id;
  }

  void search(int id, const Vec3& q, size_t& best, double& bd) const {
    const Node& n = nodes_[static_cast<size_t>(id)];
    if (n.axis < 0) {
      for (size_t i = n.begin; i < n.end; ++i) {
        const size_t k = order_[i];
        const double d2 = (pts_[k] - q).squaredNorm();
        if (d2 < bd || (d2 == bd && k < best)) bd = d2, best = k;
      }
      return;
    }
    // Left: coordinates <= split (nth_element puts order_[mid] and everything before it at or
    // below it; the right side is at or above it).
    const double d = q[n.axis] - n.split;
    const int near = d <= 0.0 ? n.left : n.right, far = d <= 0.0 ? n.right : n.left;
    search(near, q, best, bd);
    if (d * d <= bd) search(far, q, best, bd);  // <=: ties on the far side keep the lowest index
  }

  template <size_t K>
  void search_k(int id, const Vec3& q, std::array<size_t, K>& idx,
                std::array<double, K>& d2) const {
    const Node& n = nodes_[static_cast<size_t>(id)];
    if (n.axis < 0) {
      for (size_t i = n.begin; i < n.end; ++i) {
        const size_t k = order_[i];
        const double e = (pts_[k] - q).squaredNorm();
        if (!(e < d2[K - 1] || (e == d2[K - 1] && k < idx[K - 1]))) continue;
        size_t j = K - 1;  // insertion into the sorted list
        while (j > 0 && (e < d2[j - 1] || (e == d2[j - 1] && k < idx[j - 1]))) {
          d2[j] = d2[j - 1], idx[j] = idx[j - 1];
          --j;
        }
        d2[j] = e, idx[j] = k;
      }
      return;
    }
    const double d = q[n.axis] - n.split;
    const int near = d <= 0.0 ? n.left : n.right, far = d <= 0.0 ? n.right : n.left;
    search_k(near, q, idx, d2);
    if (d * d <= d2[K - 1]) search_k(far, q, idx, d2);
  }

  const std::vector<Vec3>& pts_;
  std::vector<size_t> order_;  // point indices, arranged by the tree
  std::vector<Node> nodes_;
};

// Calls f(triangle, coordinate) for every triangle of the skin that the line parallel to
// `axis` (0 x, 1 y, 2 z) through the other two coordinates (p1, p2: the next axes in cyclic
// order) crosses, with the coordinate `axis` of the crossing.
template <class F>
void for_each_crossing(const skin::SkinMesh& mesh, int axis, double p1, double p2, F f) {
  const int i1 = (axis + 1) % 3, i2 = (axis + 2) % 3;
  for (const auto& t : mesh.triangles) {
    const Vec3 &a = mesh.nodes[static_cast<size_t>(t[0])],
               &b = mesh.nodes[static_cast<size_t>(t[1])],
               &c = mesh.nodes[static_cast<size_t>(t[2])];
    const double det = (b[i1] - a[i1]) * (c[i2] - a[i2]) - (c[i1] - a[i1]) * (b[i2] - a[i2]);
    if (det == 0.0) continue;
    const double u = ((b[i1] - p1) * (c[i2] - p2) - (c[i1] - p1) * (b[i2] - p2)) / det;
    const double v = ((c[i1] - p1) * (a[i2] - p2) - (a[i1] - p1) * (c[i2] - p2)) / det;
    const double w = 1.0 - u - v;
    if (u < 0.0 || v < 0.0 || w < 0.0) continue;
    f(t, u * a[axis] + v * b[axis] + w * c[axis]);
  }
}

// The largest coordinate `axis` at which the line through (p1, p2) crosses the skin (-inf: it
// misses it).
double skin_extreme(const skin::SkinMesh& mesh, int axis, double p1, double p2) {
  double best = -std::numeric_limits<double>::infinity();
  for_each_crossing(mesh, axis, p1, p2, [&](const auto&, double x) { best = std::max(best, x); });
  return best;
}

// x of the back skin in the mid-sagittal plane at height z: the rearmost crossing of the line
// (y = 0, z) along x with the skin's backward-facing triangles (outward normal n with
// n_x < -0.3 |n|; +inf: none). A crossing of the surface, interpolated inside its triangle, not
// the nearest mesh node: the low-poly back has few mid-sagittal nodes, and a node search puts a
// joint where the mesh has a node, not where the back is (at the 5F's S1/L5 height no back node
// lies within reach, and the search found a fold of the groin 18 cm forward).
double back_skin_x(const skin::SkinMesh& mesh, double z) {
  double best = std::numeric_limits<double>::infinity();
  for_each_crossing(mesh, 0, 0.0, z, [&](const auto& t, double x) {
    const Vec3 &a = mesh.nodes[static_cast<size_t>(t[0])],
               &b = mesh.nodes[static_cast<size_t>(t[1])],
               &c = mesh.nodes[static_cast<size_t>(t[2])];
    const Vec3 n = (b - a).cross(c - a);  // outward (the skin's triangles are outward-wound)
    if (n.x() < -0.3 * n.norm()) best = std::min(best, x);
  });
  return best;
}

constexpr size_t kFirstCervical = 17;  // spine_bodies() index of C7 (L5 .. L1, T12 .. T1 below)

// Depth of the spine joints in front of the back skin, m, for the 50th male (the paper places
// the thoracic and neck joints "slightly in front of the RAMSIS joints in order to obtain a
// joint-skin distance corresponding to Kroonenberg et al. (1997)"; these are first-order
// anatomical values: skin and spinous process plus half a vertebral body).
double spine_depth(size_t level) {
  if (level < 5) return 0.070;               // lumbar
  if (level < kFirstCervical) return 0.060;  // thoracic
  return 0.050;                              // cervical, and the occipital condyles
}

// Moves the spine joints (S1/L5 .. C1/head) along x so that each lies spine_depth() in front of
// the back skin at its height (back_skin_x), scaled with the sitting height (trunk_scale,
// 1) for the lumbar and thoracic joints and with the neck's girth (neck_scale, 1) for the
// cervical joints and the occipital condyles; recomputes the vertebra points and frames. Levels
// where the back cannot be found (back_skin_x) keep their x. The neck's depth is a transverse
// dimension of its section: the shape fit sets the skin's neck to the body's neck circumference,
// and a fuller neck carries more tissue behind the spine as well (subcutaneous fat, the nuchal
// muscles), so the joints keep their share of the section's depth. Scaled with the sitting height
// alone they would stay at the 50M's depth under the nape of a heavier body of the same sitting
// height, and all of its neck's added girth would lie in front of them.
void fit_spine_to_back(Skeleton& sk, const skin::SkinMesh& mesh, double trunk_scale,
                       double neck_scale) {
  const auto& names = spine_bodies();
  std::vector<Vec3> pts;
  for (const auto& n : names) pts.push_back(sk.joint.at(n));
  for (size_t i = 0; i < pts.size(); ++i) {
    const double back = back_skin_x(mesh, pts[i].z());
    if (std::isfinite(back))
      pts[i].x() = back + spine_depth(i) * (i < kFirstCervical ? trunk_scale : neck_scale);
  }
  // The low-poly back has few mid-sagittal nodes: smooth the joint line by a 3-point moving
  // average in x (end joints kept), so that the curvature is the spine's, not the mesh's.
  std::vector<double> xs(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) xs[i] = pts[i].x();
  for (size_t i = 1; i + 1 < pts.size(); ++i) pts[i].x() = (xs[i - 1] + xs[i] + xs[i + 1]) / 3.0;
  const double dx_head = pts.back().x() - sk.joint.at("head").x();
  for (size_t i = 0; i < names.size(); ++i) {
    sk.joint[names[i]] = pts[i];
    if (i + 1 < names.size()) {
      const Vec3 d = pts[i + 1] - pts[i];
      sk.axes[names[i]] =
          Eigen::AngleAxisd(std::atan2(d.x(), d.z()), Vec3::UnitY()).toRotationMatrix();
      sk.point[names[i]] = 0.5 * (pts[i] + pts[i + 1]);
    }
  }
  for (const char* p : {"occipital_condyle", "head_cg", "vertex"}) sk.point[p].x() += dx_head;
  sk.joint["ribcage"] = sk.joint["T6"];
  sk.axes["ribcage"] = sk.axes["T6"];
}

constexpr double kElementRadius = 0.03;    // m, the thorax elements' inertia spheres
constexpr double kRibTissue = 0.025;       // m, skin to the rib surface under the lateral thorax
                                           // elements (pectoralis and subcutaneous tissue, 50M)
constexpr double kSternalTissue = 0.0127;  // m, skin to the sternum at mid-sternum: the 12.7 mm
                                           // Neathery (1974) subtracted from the hub travel for
                                           // the skin (Happee et al. 1998)

// x of the front-most crossing of the skin by the line through (y, z) along x (-inf: none).
double skin_front_x(const skin::SkinMesh& mesh, double y, double z) {
  return skin_extreme(mesh, 0, y, z);
}

// The thorax elements go under the skin: the sternal ones kSternalTissue, the lateral ones
// kRibTissue behind the front skin at their height and lateral position (scaled with the
// sitting height); the sternum's points follow.
void place_thorax_elements(Skeleton& sk, const skin::SkinMesh& mesh, double trunk_scale) {
  for (const auto& e : thorax_elements()) {
    Vec3& p = sk.joint.at(e);
    const double front = skin_front_x(mesh, p.y(), p.z());
    if (!std::isfinite(front))
      throw std::runtime_error("build_human: no skin in front of thorax element '" + e + "'");
    const bool sternal = e.find("sternum") != std::string::npos;
    p.x() = front - (sternal ? kSternalTissue : kRibTissue) * trunk_scale;
  }
  sk.point.at("sternum_upper") = sk.joint.at("thorax_sternum_upper");
  sk.point.at("mid_sternum") = sk.joint.at("thorax_sternum_mid");
  sk.point.at("sternum_lower") = sk.joint.at("thorax_sternum_lower");
}

// The skin over the front of the thorax is carried by the thorax elements, blended towards the
// spine (Happee et al. 1998: "in the thorax area the skin is supported by flexible bodies"). A
// node's weights on the thoracic vertebrae (T1..T12) and the shoulder girdle (clavicles,
// scapulae), summing to W, are split: (1 - f) W stays on those bodies (each in proportion), f W
// goes to the elements with the Gaussian partition of
// unity w_e = exp(-r_e^2 / (2 rho^2)) / sum_k exp(-r_k^2 / (2 rho^2)), r_e the distance in the
// frontal (y, z) plane from the node to element e, rho the blend radius. The envelope
// f = f_depth f_height f_lateral in [0, 1] is a product of linear ramps (continuous; of all
// ramps over a band, the linear one has the smallest largest gradient, and folds appear where the
// displacement's gradient along the surface outgrows the surface's own slope): in depth from 0 at
// the spine's joint line to 1 at the front of the chest (the sternal elements plus the sternal
// tissue, at the node's height), over the whole depth; in height from 1 at the sternal notch
// (the sternum, manubrium included, moves as one bone) to 0 8 cm above it, and from 1 2 cm below
// the lower elements to 0 10 cm
// below; laterally from 1 to 0 between 4 and 10 cm beyond the outermost elements (lengths
// scaled with the sitting height). Node positions are smooth functions of the element
// coordinates and of the reference position, so the surface deforms continuously: no gaps (the
// triangles are unchanged) and, for deflections small against the blend lengths, no folds
// (tests/unit/test_thorax.cpp).
void blend_thorax_skin(HumanBody& h, const skin::SkinMesh& mesh, const Data& data, double rho) {
  const Skeleton& sk = h.skeleton;
  const double s = h.size.sitting_height() / 0.92;
  std::vector<int> elem;
  std::vector<Vec3> pe;
  double z_bot = 1e9, y_max = 0.0;
  for (const auto& e : thorax_elements()) {
    elem.push_back(h.model.body_index(e));
    pe.push_back(sk.joint.at(e));
    z_bot = std::min(z_bot, pe.back().z());
    y_max = std::max(y_max, std::abs(pe.back().y()));
  }
  // The spine's joint line x(z), T12/L1 .. C7/T1 (the thorax's range), linearly interpolated.
  std::vector<Vec3> line;
  for (size_t i = 5; i <= 17; ++i) line.push_back(sk.joint.at(spine_bodies()[i]));
  const auto spine_x = [&](double z) {
    if (z <= line.front().z()) return line.front().x();
    for (size_t i = 0; i + 1 < line.size(); ++i)
      if (z <= line[i + 1].z()) {
        const double t = (z - line[i].z()) / (line[i + 1].z() - line[i].z());
        return line[i].x() + t * (line[i + 1].x() - line[i].x());
      }
    return line.back().x();
  };
  // The trunk's carriers: the thoracic vertebrae and the shoulder girdle (the rig weights the
  // pectoral skin partly to the clavicle and scapula bones; over the chest wall it is the chest
  // wall that carries it).
  // The front of the chest x(z): the sternal elements' line plus the sternal tissue, linearly
  // interpolated (held beyond the ends).
  std::vector<Vec3> sternum;
  for (const char* e : {"thorax_sternum_lower", "thorax_sternum_mid", "thorax_sternum_upper"})
    sternum.push_back(sk.joint.at(e) + Vec3(kSternalTissue * s, 0.0, 0.0));
  const auto front_x = [&](double z) {
    if (z <= sternum.front().z()) return sternum.front().x();
    for (size_t i = 0; i + 1 < sternum.size(); ++i)
      if (z <= sternum[i + 1].z()) {
        const double t = (z - sternum[i].z()) / (sternum[i + 1].z() - sternum[i].z());
        return sternum[i].x() + t * (sternum[i + 1].x() - sternum[i].x());
      }
    return sternum.back().x();
  };
  const auto ramp = [](double t) { return std::clamp(t, 0.0, 1.0); };
  const double z_notch = sk.point.at("suprasternale").z();
  const auto thoracic = [&](int b) {
    const std::string& n = h.model.body_name[static_cast<size_t>(b)];
    return (n.size() <= 3 && n[0] == 'T') || n.ends_with("_clavicle") || n.ends_with("_scapula");
  };
  // Adds the elements as carriers of point p (reference posture) with the total weight W, by
  // the Gaussian partition of unity; renormalises the attachment's weights.
  const auto carry = [&](NodeAttachment& at, const Vec3& p, double W) {
    std::vector<double> w(elem.size());
    double sum = 0.0;
    for (size_t e = 0; e < elem.size(); ++e) {
      const double r2 = std::pow(p.y() - pe[e].y(), 2) + std::pow(p.z() - pe[e].z(), 2);
      w[e] = std::exp(-r2 / (2.0 * rho * rho));
      sum += w[e];
    }
    for (size_t e = 0; e < elem.size(); ++e) {
      if (w[e] / sum < 1e-6) continue;  // negligible: dropped
      const auto k = static_cast<size_t>(elem[e]);
      at.body.push_back(elem[e]);
      at.weight.push_back(W * w[e] / sum);
      at.local.push_back(data.R_base[k].transpose() * (p - data.p_base[k]));
    }
    double total = 0.0;
    for (double x : at.weight) total += x;
    for (double& x : at.weight) x /= total;
  };
  for (size_t n = 0; n < mesh.nodes.size(); ++n) {
    const Vec3& p = mesh.nodes[n];
    // Depth as the fraction of the chest's depth at the node's height, from the spine's joint
    // line (0) to the front skin in the mid-sagittal plane (1).
    const double xi = (p.x() - spine_x(p.z())) / (front_x(p.z()) - spine_x(p.z()));
    const double f = ramp(xi) * ramp((p.z() - (z_bot - 0.10 * s)) / (0.08 * s)) *
                     ramp(((z_notch + 0.08 * s) - p.z()) / (0.08 * s)) *
                     ramp(((y_max + 0.10 * s) - std::abs(p.y())) / (0.06 * s));
    if (f <= 0.0) continue;
    NodeAttachment& at = h.attachment[n];
    double W = 0.0;
    for (size_t k = 0; k < at.body.size(); ++k)
      if (thoracic(at.body[k])) {
        W += f * at.weight[k];
        at.weight[k] *= 1.0 - f;
      }
    if (W <= 0.0) continue;
    carry(at, p, W);
  }
  // The belt routing points on the front of the chest: carried by the elements alone (f = 1,
  // they lie on the front skin), with the same partition of unity.
  for (const char* name : {"belt_chest", "belt_chest_left", "belt_chest_right",
                           "belt_diagonal_upper", "belt_diagonal_lower"}) {
    NodeAttachment at;
    carry(at, landmark_position(h.model, data, h.model.landmark_index(name)), 1.0);
    h.blended_points[name] = at;
  }
}

// The skin node that is most extreme along `dir` among the nodes within `radius` of the line
// through `p` along `dir` (the point where a belt running along -dir would touch the skin).
Vec3 skin_point_along(const skin::SkinMesh& mesh, const Vec3& p, const Vec3& dir, double radius) {
  double best = -std::numeric_limits<double>::infinity();
  Vec3 out = p;
  for (const auto& n : mesh.nodes) {
    const Vec3 d = n - p;
    const double along = d.dot(dir);
    if ((d - along * dir).norm() > radius) continue;
    if (along > best) best = along, out = n;
  }
  return out;
}

// Belt routing points on the skin (the skin nodes where belts rest), carried by the segment
// under them: shoulder points on top of each shoulder midway between the neck and the acromion,
// the chest point in front of the mid-sternum, lap points in front of each ASIS.
void add_belt_points(HumanGeometry& g, const Skeleton& sk, const skin::SkinMesh& mesh) {
  for (const std::string side : {"left", "right"}) {
    // On top of the shoulder: the highest crossing of the skin by the vertical through the
    // midpoint (a ray cast: the node search it replaces found a node under the shoulder on the
    // low-poly 5F skin).
    Vec3 mid = 0.5 * (sk.joint.at(side + "_clavicle") + sk.point.at(side + "_acromion"));
    mid.z() = skin_extreme(mesh, 2, mid.x(), mid.y());
    if (!std::isfinite(mid.z()))
      throw std::runtime_error("build_human: no skin above the " + side + " shoulder");
    g.landmarks.push_back({"belt_shoulder_" + side, side + "_clavicle", mid});
    g.landmarks.push_back(
        {"belt_lap_" + side, "pelvis",
         skin_point_along(mesh, sk.point.at("asis_" + side), Vec3::UnitX(), 0.02)});
  }
  g.landmarks.push_back({"belt_chest", "thorax_sternum_mid",
                         skin_point_along(mesh, sk.point.at("mid_sternum"), Vec3::UnitX(), 0.02)});
  // Where a harness shoulder strap crosses the chest: at mid-sternum height, midway (laterally)
  // between the strap's shoulder and lap points, on the front of the chest.
  const size_t first = g.landmarks.size() - 5;  // belt_shoulder_left, belt_lap_left, ... right
  for (int s = 0; s < 2; ++s) {
    const Vec3& shoulder = g.landmarks[first + 2 * static_cast<size_t>(s)].position;
    const Vec3& lap = g.landmarks[first + 2 * static_cast<size_t>(s) + 1].position;
    Vec3 p = sk.point.at("mid_sternum");
    p.y() = 0.5 * (shoulder.y() + lap.y());
    const Vec3 q = skin_point_along(mesh, p, Vec3::UnitX(), 0.02);
    // Carried by the thorax element nearest in the frontal plane.
    std::string carrier = "ribcage";
    double best = std::numeric_limits<double>::infinity();
    for (const auto& e : thorax_elements()) {
      const Vec3& c = sk.joint.at(e);
      const double r = std::hypot(c.y() - q.y(), c.z() - q.z());
      if (r < best) best = r, carrier = e;
    }
    g.landmarks.push_back({std::string("belt_chest_") + (s == 0 ? "left" : "right"), carrier, q});
  }
  // Where a 3-point belt's diagonal (left shoulder to right hip) crosses the upper and the lower
  // row of thorax elements: on the straight line from belt_shoulder_left to belt_lap_right at
  // the rows' heights, on the front skin, carried by the nearest element.
  const Vec3 sh = g.landmarks[first].position;       // belt_shoulder_left
  const Vec3 lap = g.landmarks[first + 3].position;  // belt_lap_right
  for (const char* row : {"upper", "lower"}) {
    const double z = sk.joint.at(std::string("thorax_") + row + "_left").z();
    const double t = (sh.z() - z) / (sh.z() - lap.z());
    Vec3 p = sh + t * (lap - sh);
    p.x() = skin_front_x(mesh, p.y(), p.z());
    if (!std::isfinite(p.x()))
      throw std::runtime_error("build_human: no skin under the belt's diagonal at y = " +
                               std::to_string(p.y()) + ", z = " + std::to_string(p.z()) + " m");
    std::string carrier;
    double best = std::numeric_limits<double>::infinity();
    for (const auto& e : thorax_elements()) {
      const Vec3& c = sk.joint.at(e);
      const double r = std::hypot(c.y() - p.y(), c.z() - p.z());
      if (r < best) best = r, carrier = e;
    }
    g.landmarks.push_back({std::string("belt_diagonal_") + row, carrier, p});
  }
}

}  // namespace

double segment_density(const std::string& segment) {
  // kg/m^3, Dempster (1955); see human.hpp.
  const auto ends = [&](const char* suffix) { return segment.ends_with(suffix); };
  const auto starts = [&](const char* prefix) { return segment.starts_with(prefix); };
  const bool side = starts("left_") || starts("right_");
  if (segment == "head" || (segment.size() == 2 && segment[0] == 'C')) return 1110.0;
  if (segment == "ribcage" || segment.starts_with("thorax_") ||
      (segment.size() <= 3 && segment[0] == 'T'))
    return 920.0;
  if (segment == "pelvis" || (segment.size() == 2 && segment[0] == 'L')) return 1010.0;
  if (side) {
    if (ends("_clavicle") || ends("_scapula")) return 1040.0;
    if (ends("_upper_arm")) return 1070.0;
    if (ends("_forearm")) return 1130.0;
    if (ends("_hand") || segment.find("_thumb") != std::string::npos ||
        segment.find("_fingers") != std::string::npos)
      return 1160.0;
    if (ends("_thigh")) return 1050.0;
    if (ends("_shank")) return 1090.0;
    if (ends("_foot") || ends("_toes")) return 1100.0;
  }
  throw std::invalid_argument("segment_density: unknown segment '" + segment + "'");
}

HumanBody build_human(const anthropometry::BodySize& size) {
  return build_human(size, *default_model_data());
}

HumanBody build_human(const anthropometry::BodySize& size, const ModelData& md) {
  return build_human(size, md, ShapeFitOptions{});
}

HumanBody build_human(const anthropometry::BodySize& size, const ModelData& md,
                      const ShapeFitOptions& options) {
  const anthropometry::Limits limits = anthropometry::limits(size.sex, md.regressions);
  anthropometry::validate(size, limits);
  HumanBody h;
  h.size = size;
  const anthropometry::Dimensions dims = anthropometry::predict(size, md.regressions);

  // The skin, seated (skin::pose_seated). Its posture (limb directions, trunk and neck
  // inclination, measured on the posed rig) is given to the skeleton, so that the joints built
  // from the regressions lie in the skin's limbs; the joint positions themselves come from the
  // regressions, not from the rig.
  // The skin's shape fitted to the body's dimensions (the template is const; its target cache is
  // guarded).
  // (through the stores of fits: hbm/body/shape_store.hpp)
  h.shape = body_shape_fit(md, size, options);
  skin::SkinMesh mesh = skin::pose_seated(skin::build_skin(md.skin, h.shape.targets));
  const skin::Skeleton& rig = mesh.skeleton;
  auto head_of = [&](const char* bone) { return rig.head[static_cast<size_t>(rig.at(bone))]; };
  auto dir = [&](const char* a, const char* b) {
    return Vec3(head_of(b) - head_of(a)).normalized();
  };
  SeatedPosture posture;
  posture.thigh_dir = dir("upperleg01.L", "lowerleg01.L");
  posture.shank_dir = dir("lowerleg01.L", "foot.L");
  posture.upper_arm_dir = dir("upperarm01.L", "lowerarm01.L");
  posture.forearm_dir = dir("lowerarm01.L", "wrist.L");
  const Vec3 rig_hips = 0.5 * (head_of("upperleg01.L") + head_of("upperleg01.R"));
  const Vec3 trunk = head_of("neck01") - rig_hips;
  posture.torso_recline = std::atan2(-trunk.x(), trunk.z());
  const Vec3 neck = head_of("head") - head_of("neck01");
  posture.neck_flexion = std::atan2(neck.x(), neck.z()) - 0.30;  // 0.30: kNeckForward
  // The skeleton's cervicale (its C7/T1 joint) at the body's cervical_reference_body: the
  // spine's length follows the stature and the sitting height, not the mass (see shape.hpp).
  anthropometry::Dimensions::Map skeletal = dims.values();
  skeletal.at("cervicaleheight") = md.regressions.of(size.sex).regression("cervicaleheight")(
      cervical_reference_body(size, md.regressions));
  h.skeleton = make_skeleton(size, anthropometry::Dimensions(std::move(skeletal)), posture, limits);
  Skeleton& sk = h.skeleton;

  // Align: scale uniformly to the erect sitting height about the rig's hip midpoint, which goes
  // to the H-point (the origin) fore-aft and laterally; vertically the skin's seat surface goes
  // to the skeleton's (so that the skin sits on the seat the skeleton's hip height refers to).
  // The rig's hip midpoint then lies h.rig_hip_height above the H-point.
  const double scale = size.sitting_height() / skin::sitting_height(mesh);
  Vec3 shift = Vec3::Zero();
  shift.z() = sk.seat_height - (skin::seat_height(mesh) - rig_hips.z()) * scale;
  const auto place = [&](const Vec3& p) -> Vec3 { return (p - rig_hips) * scale + shift; };
  // The posing of the skin as rigid transforms per rig bone (the same as pose_seated's), so that
  // any point of the standing body can be carried to the placed seated one by the blend of its
  // nearest node's bones (see the volume integration below).
  const std::vector<Eigen::Isometry3d> bone_T =
      skin::bone_transforms(mesh.rest_skeleton, skin::seated_pose(mesh.rest_skeleton));
  // Linear blend skinning is affine in the point: per node, the blend of its bones' transforms
  // (sum of w_b T_b) once, so that carrying a point costs one affine map.
  std::vector<Eigen::Affine3d> node_T(mesh.nodes.size());
  for (size_t n = 0; n < mesh.nodes.size(); ++n) {
    Eigen::Affine3d& T = node_T[n];
    T.matrix().setZero();
    for (const auto& [b, w] : mesh.bone_weights[n])
      T.matrix() += w * bone_T[static_cast<size_t>(b)].matrix();
    T.matrix().row(3) << 0.0, 0.0, 0.0, 1.0;
  }
  const auto blend = [&](const Vec3& p, size_t node) -> Vec3 { return node_T[node] * p; };
  const Vec3 seat_shift = mesh.nodes[0] - blend(mesh.rest_nodes[0], 0);  // pose_seated's lift
  const auto to_seated = [&](const Vec3& p, size_t node) {
    return place(blend(p, node) + seat_shift);
  };
  for (auto& p : mesh.nodes) p = place(p);
  for (auto& p : mesh.skeleton.head) p = place(p);
  for (auto& p : mesh.skeleton.tail) p = place(p);
  h.rig_hip_height = shift.z();
  skin::update_normals_and_areas(mesh);
  // The spine depths are the 50M's (spine_depth): the trunk's scaled by the sitting height over
  // the 50M's (0.92 m), the neck's by the neck circumference over the 50M preset's (both from
  // the regressions: 1 for the 50M).
  const double neck_scale =
      dims.at("neckcircumference") /
      anthropometry::predict(anthropometry::preset("50M"), md.regressions).at("neckcircumference");
  fit_spine_to_back(h.skeleton, mesh, size.sitting_height() / 0.92, neck_scale);
  place_thorax_elements(h.skeleton, mesh, size.sitting_height() / 0.92);
  if (!skin::is_closed_manifold(mesh))
    throw std::runtime_error("build_human: the seated skin is not a closed manifold surface");

  // Rig bones -> segments; each node's weights summed per segment.
  h.segment_of_bone.resize(mesh.bone_names.size());
  for (size_t b = 0; b < mesh.bone_names.size(); ++b)
    h.segment_of_bone[b] = segment_of(mesh.bone_names[b]);
  std::vector<std::map<std::string, double>> node_seg(mesh.nodes.size());
  std::vector<std::string> node_region(mesh.nodes.size());  // dominant region, spine unsliced
  for (size_t n = 0; n < mesh.nodes.size(); ++n) {
    std::map<std::string, double> region;
    for (const auto& [b, w] : mesh.bone_weights[n]) {
      const std::string& r = h.segment_of_bone[static_cast<size_t>(b)];
      region[r] += w;
      node_seg[n][resolve(sk, r, mesh.nodes[n].z())] += w;
    }
    double best = -1.0;
    for (const auto& [r, w] : region)
      if (w > best) best = w, node_region[n] = r;
    // The rig spreads the shoulder girdle's weights thinly over the upper trunk, so that almost
    // no node is dominated by a clavicle or shoulder bone: a node goes to the clavicle or the
    // scapula when that bone carries at least kGirdleWeight of it.
    double girdle = 0.0;
    for (const auto& [r, w] : region)
      if ((r.ends_with("_clavicle") || r.ends_with("_scapula")) && w >= kGirdleWeight && w > girdle)
        girdle = w, node_region[n] = r;
  }

  // The volume integrals (below) per segment, through the store of the body's derived data
  // (hbm/body/shape_store.hpp): what a store holds for this body is read instead.
  struct Acc {
    double n = 0.0;          // cells
    Vec3 s = Vec3::Zero();   // sum of cell centres, m
    Mat3 ss = Mat3::Zero();  // sum of outer products, m^2
  };
  // Segments by index (the loop below runs per cell: no string work in it).
  const auto& table = segment_table();
  std::map<std::string, int> seg_index;
  for (size_t i = 0; i < table.size(); ++i) seg_index[table[i].name] = static_cast<int>(i);
  std::vector<Acc> acc(table.size());
  const double hc = 0.004;           // m, final cell edge
  const double cell = hc * hc * hc;  // m^3
  double volume = 0.0;
  const auto integrate = [&] {
    // Volume integration on a regular grid over the STANDING skin (its rest posture, before
    // posing: linear blend skinning loses volume at the flexed hips and knees, about 8 %, so the
    // seated surface would under-weigh the thighs): the interior found column by column (parity of
    // the crossings of a vertical ray); each cell carried to the seated, placed body by the bones
    // of its nearest skin node (as that node is), then given to that node's segment (spine regions
    // sliced by the carried cell's height, pelvis and thigh split by the hip plane). Cells are
    // cubes of edge hc in the final (scaled) body.
    for (size_t n = 0; n < mesh.nodes.size(); ++n)
      if ((to_seated(mesh.rest_nodes[n], n) - mesh.nodes[n]).norm() > 1e-9)
        throw std::logic_error(
            "build_human: the skin's bone transforms do not reproduce its posing");
    const double hr = hc / scale;  // the same edge on the unscaled standing skin
    const std::vector<Vec3>& rest = mesh.rest_nodes;
    const NearestPoint nearest(rest);
    const skin::Box box = skin::bounding_box(rest);
    const int nx = static_cast<int>(std::ceil(box.size().x() / hr));
    const int ny = static_cast<int>(std::ceil(box.size().y() / hr));
    // Regions on the canonical shape. By nearest node of the body's own skin, a cell's region moved
    // with the body's shape: where a region's skin moves out (a thicker neck, fuller arms), the
    // nodes of its neighbours become the nearest ones to the interior, and the region loses flesh
    // as the body grows (T2 gave the base of the neck to the clavicles from 64 to 72 kg at 1.74 m;
    // at 1.63 m a woman's T7 gave 12 % of its slice to the scapulae and the upper arms from 60 to
    // 80 kg). Instead, each cell is carried to the canonical shape, the skin of
    // the sex's mean target set (shape_targets with u = 0, standing, unscaled), by the skin's
    // displacement from that shape interpolated at the cell (inverse squared distance weights of
    // its kCanonNodes nearest nodes, evaluated on a lattice of kCanonStride cells and interpolated
    // trilinearly), and takes the region of its nearest node there: the same point of the body
    // belongs to the same segment whatever the body's size.
    const std::vector<Vec3> canon =
        skin::build_skin(md.skin,
                         shape_targets(size.sex, std::vector<double>(kShapeParameters, 0.0)))
            .rest_nodes;
    if (canon.size() != rest.size())
      throw std::logic_error("build_human: the canonical skin has another node count");
    const NearestPoint nearest_canon(canon);
    const double eps2 = 1e-6 / (scale * scale);  // (1 mm)^2 unscaled, keeps the weights finite
    const auto displacement_at = [&](const Vec3& q) -> Vec3 {
      std::array<size_t, kCanonNodes> ki;
      std::array<double, kCanonNodes> kd;
      nearest.nearest_k(q, ki, kd);
      Vec3 d = Vec3::Zero();
      double ws = 0.0;
      for (size_t k = 0; k < kCanonNodes; ++k) {
        const double w = 1.0 / (kd[k] + eps2);
        d += w * (rest[ki[k]] - canon[ki[k]]);
        ws += w;
      }
      return d / ws;
    };
    const double hl = kCanonStride * hr;  // lattice spacing, unscaled
    const int lx = static_cast<int>(std::ceil(box.size().x() / hl)) + 2;
    const int ly = static_cast<int>(std::ceil(box.size().y() / hl)) + 2;
    const int lz = static_cast<int>(std::ceil(box.size().z() / hl)) + 2;
    std::vector<Vec3> lattice(static_cast<size_t>(lx) * static_cast<size_t>(ly) *
                              static_cast<size_t>(lz));
    std::vector<char> lattice_done(lattice.size(), 0);
    const auto displacement = [&](const Vec3& q) -> Vec3 {
      const Vec3 u = (q - box.min) / hl;
      const int i0 = std::clamp(static_cast<int>(std::floor(u.x())), 0, lx - 2);
      const int j0 = std::clamp(static_cast<int>(std::floor(u.y())), 0, ly - 2);
      const int k0 = std::clamp(static_cast<int>(std::floor(u.z())), 0, lz - 2);
      const double fx = u.x() - i0, fy = u.y() - j0, fz = u.z() - k0;
      Vec3 d = Vec3::Zero();
      for (int c = 0; c < 8; ++c) {
        const int i = i0 + (c & 1), j = j0 + ((c >> 1) & 1), k = k0 + ((c >> 2) & 1);
        const size_t at =
            (static_cast<size_t>(i) * static_cast<size_t>(ly) + static_cast<size_t>(j)) *
                static_cast<size_t>(lz) +
            static_cast<size_t>(k);
        if (!lattice_done[at]) {
          lattice[at] = displacement_at(box.min + Vec3(i, j, k) * hl);
          lattice_done[at] = 1;
        }
        const double w = ((c & 1) ? fx : 1.0 - fx) * (((c >> 1) & 1) ? fy : 1.0 - fy) *
                         (((c >> 2) & 1) ? fz : 1.0 - fz);
        d += w * lattice[at];
      }
      return d;
    };
    std::vector<std::vector<double>> crossings(static_cast<size_t>(nx) * static_cast<size_t>(ny));
    for (const auto& t : mesh.triangles) {
      const Vec3 &a = rest[static_cast<size_t>(t[0])], &b = rest[static_cast<size_t>(t[1])],
                 &c = rest[static_cast<size_t>(t[2])];
      const double x0 = std::min({a.x(), b.x(), c.x()}), x1 = std::max({a.x(), b.x(), c.x()});
      const double y0 = std::min({a.y(), b.y(), c.y()}), y1 = std::max({a.y(), b.y(), c.y()});
      const int i0 = std::max(0, static_cast<int>(std::floor((x0 - box.min.x()) / hr - 0.5)));
      const int i1 = std::min(nx - 1, static_cast<int>(std::ceil((x1 - box.min.x()) / hr - 0.5)));
      const int j0 = std::max(0, static_cast<int>(std::floor((y0 - box.min.y()) / hr - 0.5)));
      const int j1 = std::min(ny - 1, static_cast<int>(std::ceil((y1 - box.min.y()) / hr - 0.5)));
      const double det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
      if (det == 0.0) continue;
      for (int i = i0; i <= i1; ++i)
        for (int j = j0; j <= j1; ++j) {
          const double px = box.min.x() + (i + 0.5) * hr, py = box.min.y() + (j + 0.5) * hr;
          const double u = ((b.x() - px) * (c.y() - py) - (c.x() - px) * (b.y() - py)) / det;
          const double v = ((c.x() - px) * (a.y() - py) - (a.x() - px) * (c.y() - py)) / det;
          const double w = 1.0 - u - v;
          if (u < 0.0 || v < 0.0 || w < 0.0) continue;
          crossings[static_cast<size_t>(i) * static_cast<size_t>(ny) + static_cast<size_t>(j)]
              .push_back(u * a.z() + v * b.z() + w * c.z());
        }
    }
    constexpr int kSliced = -1;      // the trunk's rig region: the column, sliced by height
    constexpr int kNeckRegion = -2;  // the neck's: the column or the head (see c0c1 below)
    std::vector<int> node_seg_index(mesh.nodes.size());
    std::vector<char> node_trunk(mesh.nodes.size(), 0);
    for (size_t n = 0; n < mesh.nodes.size(); ++n) {
      const std::string& r = node_region[n];
      node_trunk[n] = r == kTrunk;
      node_seg_index[n] = r == kTrunk ? kSliced : r == kNeck ? kNeckRegion : seg_index.at(r);
    }
    const int pelvis_i = seg_index.at("pelvis");
    const std::array<int, 2> thigh_i = {seg_index.at("left_thigh"), seg_index.at("right_thigh")};
    std::array<Vec3, 2> hip_c, hip_axis;
    for (int side = 0; side < 2; ++side) {
      const std::string pre = side == 0 ? "left_" : "right_";
      hip_c[static_cast<size_t>(side)] = sk.joint.at(pre + "thigh");
      hip_axis[static_cast<size_t>(side)] =
          (sk.joint.at(pre + "shank") - hip_c[static_cast<size_t>(side)]).normalized();
    }
    // The column's slices: pelvis below S1/L5, each vertebra L5 .. C1 between its lower joint and
    // the next one up (C1 up to the C0C1 joint), the head above C0C1; a cell is split between
    // slices by its height overlap.
    const auto& spine = spine_bodies();
    std::vector<int> slice_seg = {pelvis_i};
    std::vector<double> slice_lo = {-std::numeric_limits<double>::infinity()};
    std::vector<double> slice_hi = {sk.joint.at(spine[0]).z()};
    for (size_t i = 0; i < 25; ++i) {  // L5 .. C1, head
      slice_seg.push_back(seg_index.at(spine[i]));
      slice_lo.push_back(sk.joint.at(spine[i]).z());
      slice_hi.push_back(i + 1 < 25 ? sk.joint.at(spine[i + 1]).z()
                                    : std::numeric_limits<double>::infinity());
    }
    // Head and neck: the rig's weights put the boundary between the head and the neck at the
    // mesh's node spacing (2-3 cm, coarser than a cervical slice of about 1 cm), and where they put
    // it moves with the shape targets: the corpulence target's flesh under the chin and over the
    // throat is weighted to the head, so that, by nearest node, a heavier body gave more of the
    // front of its neck to the head (60 to 90 kg at the 50M's stature: the head region took 79 then
    // 113 cm^3 of the neck between 10 and 40 % of its height). The boundary is anatomical instead,
    // and geometric, for every cell of the head's or the neck's rig region (the other regions keep
    // theirs). In the sagittal plane: behind the C0C1 joint the horizontal through it (below the
    // occipital condyles lies the nape, the suboccipital muscles over C1 and C2; the skull above);
    // in front of it the line from the joint to the chin (the rig's jaw tail, a vertex of the
    // chin): the lower border of the mandible from the chin to its angle, continued to the
    // condyles, below which lie the submandibular and submental soft tissues, the front of the neck
    // (the limit of head and neck in topographic anatomy runs along the margin and angle of the
    // mandible to the mastoid process). A cell below the boundary goes to the column (sliced by
    // height), one above it to the head; a cell the boundary crosses is shared by its height, so
    // that the boundary moves smoothly with the body's shape.
    const int head_i = seg_index.at("head");
    const Vec3 c0c1 = sk.joint.at("head");
    const Vec3 chin = mesh.skeleton.tail[static_cast<size_t>(mesh.skeleton.at("jaw"))];
    if (!(chin.x() - c0c1.x() > 0.02) || !(chin.z() < c0c1.z()))
      throw std::runtime_error("build_human: the skin's chin (x " + std::to_string(chin.x()) +
                               ", z " + std::to_string(chin.z()) +
                               " m) is not in front of and below the C0C1 joint");
    const double jaw_slope = (chin.z() - c0c1.z()) / (chin.x() - c0c1.x());  // 1, dz/dx < 0
    // m, the height of a (seated, placed) point above the head's boundary (negative below it)
    const auto above_head_boundary = [&](const Vec3& p) {
      return p.z() - c0c1.z() - jaw_slope * std::max(0.0, p.x() - c0c1.x());
    };
    const double z_l5 = sk.joint.at("L5").z();
    const auto add = [&](int seg, double w, const Vec3& p) {
      Acc& a = acc[static_cast<size_t>(seg)];
      a.n += w;
      a.s += w * p;
      a.ss += w * p * p.transpose();
    };
    std::vector<double> share(slice_seg.size());
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < ny; ++j) {
        auto& zs =
            crossings[static_cast<size_t>(i) * static_cast<size_t>(ny) + static_cast<size_t>(j)];
        if (zs.size() < 2) continue;
        std::sort(zs.begin(), zs.end());
        const double px = box.min.x() + (i + 0.5) * hr, py = box.min.y() + (j + 0.5) * hr;
        for (size_t k = 0; k + 1 < zs.size(); k += 2) {
          // The column's interior interval [zs[k], zs[k+1]] is exact: a cell it enters only in
          // part counts for the part (fraction f of its height, centred on that part), so that a
          // segment's volume does not jump by whole cells as the grid slides over the skin from
          // one body size to the next.
          const int k0 = static_cast<int>(std::floor((zs[k] - box.min.z()) / hr));
          const int k1 = static_cast<int>(std::floor((zs[k + 1] - box.min.z()) / hr));
          for (int kz = k0; kz <= k1; ++kz) {
            const double c0 = box.min.z() + kz * hr;
            const double z0 = std::max(zs[k], c0), z1 = std::min(zs[k + 1], c0 + hr);
            if (!(z1 > z0)) continue;
            const double f = (z1 - z0) / hr;  // 1, the cell's share inside the skin
            const Vec3 pr(px, py, 0.5 * (z0 + z1));
            const size_t best = nearest(pr);
            const Vec3 p = to_seated(pr, best);
            // The cell's region: its nearest node on the canonical shape (see canon above).
            const size_t reg = nearest_canon(pr - displacement(pr));
            // The region's segment. Hip: between the pelvis and a thigh the boundary is
            // anatomical, the plane through the hip joint centre normal to the thigh's axis (de
            // Leva's proximal thigh endpoint): flesh beyond it on that side is thigh, behind it
            // pelvis. The trunk and neck column is sliced by the cell's height interval.
            int seg = node_seg_index[reg];
            if (seg == pelvis_i || seg == thigh_i[0] || seg == thigh_i[1] ||
                (node_trunk[reg] && p.z() < z_l5)) {
              const size_t side = p.y() >= 0.0 ? 0 : 1;
              seg = (p - hip_c[side]).dot(hip_axis[side]) > 0.0 ? thigh_i[side] : pelvis_i;
            }
            // Head and neck (see c0c1 above): the part of a head- or neck-region cell below the
            // head's boundary (by the cell's height, f hc) goes to the column, the rest to the
            // head.
            double column = seg == kSliced ? 1.0 : 0.0;
            if (seg == head_i || seg == kNeckRegion) {
              column = std::clamp(0.5 - above_head_boundary(p) / (f * hc), 0.0, 1.0);
              seg = head_i;
            }
            if (column < 1.0) add(seg, f * (1.0 - column), p);
            if (column > 0.0) {
              // The column's part of the cell is its lower part (below the head's boundary).
              const double lo = p.z() - 0.5 * f * hc, hi = lo + column * f * hc;
              double total = 0.0;
              for (size_t k = 0; k < slice_seg.size(); ++k) {
                share[k] = std::max(0.0, std::min(hi, slice_hi[k]) - std::max(lo, slice_lo[k]));
                total += share[k];
              }
              if (total > 0.0) {
                for (size_t k = 0; k < slice_seg.size(); ++k)
                  if (share[k] > 0.0) add(slice_seg[k], f * column * share[k] / total, p);
              } else {  // joints not ordered in height
                add(seg_index.at(resolve(sk, node_region[reg], p.z())), f * column, p);
              }
            }
            volume += f * cell;
          }
        }
      }
  };
  {
    std::vector<double> flat;
    if (read_volume_integrals(md, size, flat, options) && flat.size() == 13 * acc.size() + 1) {
      for (size_t k = 0; k < acc.size(); ++k) {
        const double* x = flat.data() + 13 * k;
        acc[k].n = x[0];
        acc[k].s = Vec3(x[1], x[2], x[3]);
        for (int e = 0; e < 9; ++e) acc[k].ss(e / 3, e % 3) = x[4 + e];
      }
      volume = flat.back();
    } else {
      integrate();
      flat.clear();
      for (const Acc& a : acc) {
        flat.push_back(a.n);
        for (int e = 0; e < 3; ++e) flat.push_back(a.s[e]);
        for (int e = 0; e < 9; ++e) flat.push_back(a.ss(e / 3, e % 3));
      }
      flat.push_back(volume);
      store_volume_integrals(md, size, flat, options);
    }
  }
  if (volume <= 0.0) throw std::runtime_error("build_human: the skin encloses no volume");
  h.density = size.mass / volume;
  double unscaled = 0.0;  // kg, the mass at the unscaled segment densities
  for (const auto& d : segment_table())
    unscaled += segment_density(d.name) * cell * acc[static_cast<size_t>(seg_index.at(d.name))].n;
  h.density_scale = size.mass / unscaled;
  // The thorax elements' masses (thorax.json, 50M; scaled with the body mass) are taken from
  // the thoracic slices T1..T12, uniformly (each slice keeps its centre of mass and its radii of
  // gyration and loses the same fraction of its mass): the total mass is unchanged, and the
  // elements' mass sits at the front of the chest, where the chest wall is.
  std::vector<double> element_mass(thorax_elements().size(), 0.0);  // kg
  double elements_total = 0.0;                                      // kg
  for (const auto& e : md.thorax.elements) {
    const auto it = std::find(thorax_elements().begin(), thorax_elements().end(), e.name);
    if (it == thorax_elements().end())
      throw std::invalid_argument("thorax data: element '" + e.name +
                                  "' is not a thorax segment of the model");
    const auto k = static_cast<size_t>(it - thorax_elements().begin());
    element_mass[k] = e.mass * size.mass / 75.7;
    elements_total += element_mass[k];
  }
  {
    double thoracic = 0.0;  // kg, T1..T12
    for (size_t i = 5; i <= 16; ++i)
      thoracic += h.density_scale * segment_density(spine_bodies()[i]) * cell *
                  acc[static_cast<size_t>(seg_index.at(spine_bodies()[i]))].n;
    if (elements_total >= 0.5 * thoracic)
      throw std::runtime_error("build_human: the thorax elements (" +
                               std::to_string(elements_total) +
                               " kg) would take more than half the thoracic slices' mass");
    const double keep = 1.0 - elements_total / thoracic;
    for (size_t i = 5; i <= 16; ++i) {
      Acc& a = acc[static_cast<size_t>(seg_index.at(spine_bodies()[i]))];
      a.n *= keep;
      a.s *= keep;
      a.ss *= keep;
    }
  }

  // Segment inertias about their joint centres, in their body frames.
  HumanGeometry g;
  for (const auto& d : segment_table()) {
    SegmentGeometry s;
    s.name = d.name;
    s.joint_centre = sk.joint.at(d.name);
    s.axes = sk.axes.at(d.name);
    const Acc& a = acc[static_cast<size_t>(seg_index.at(d.name))];
    const auto te = std::find(thorax_elements().begin(), thorax_elements().end(), d.name);
    if (te != thorax_elements().end()) {
      // A thorax element: its mass as a sphere of radius kElementRadius at its origin (on a
      // prismatic joint only its mass acts on it; the sphere keeps the inertia positive).
      const double m = element_mass[static_cast<size_t>(te - thorax_elements().begin())];
      const double i = 0.4 * m * kElementRadius * kElementRadius;
      s.inertia = Inertia::from_com(m, Vec3::Zero(), Mat3::Identity() * i);
    } else if (a.n > 0.0) {
      const double m = h.density_scale * segment_density(d.name) * cell * a.n;
      const Vec3 c = a.s / a.n;
      // Second moment about the centroid plus each cell's own (m_cell hc^2 / 6 per axis).
      const Mat3 cov = a.ss / a.n - c * c.transpose();
      Mat3 Ic = m * (cov.trace() * Mat3::Identity() - cov) + m * hc * hc / 6.0 * Mat3::Identity();
      const Mat3& R = s.axes;
      s.inertia =
          Inertia::from_com(m, R.transpose() * (c - s.joint_centre), R.transpose() * Ic * R);
    }
    g.segments.push_back(s);
  }
  for (const auto& [name, p] : sk.point) {
    // Each named point on the segment that carries it anatomically.
    std::string seg = "pelvis";
    if (name == "head_cg" || name == "occipital_condyle" || name == "vertex")
      seg = "head";
    else if (name == "suprasternale")
      seg = "ribcage";
    else if (name == "mid_sternum")
      seg = "thorax_sternum_mid";
    else if (name == "sternum_upper" || name == "sternum_lower")
      seg = "thorax_" + name;
    else if (std::find(spine_bodies().begin(), spine_bodies().end(), name) != spine_bodies().end())
      seg = name;
    else if (name.find("acromion") != std::string::npos)
      seg = name.substr(0, name.find('_') + 1) + "scapula";
    else if (name.find("fingertip") != std::string::npos)
      seg = name.substr(0, name.find('_') + 1) + "fingers3";
    else if (name.find("knee") != std::string::npos)
      seg = name.substr(0, name.find('_') + 1) + "shank";
    else if (name.find("ankle") != std::string::npos || name.find("heel") != std::string::npos ||
             name.find("toe_tip") != std::string::npos)
      seg = name.substr(0, name.find('_') + 1) + "foot";
    else if (name.find("_hip") != std::string::npos)
      seg = name.substr(0, name.find('_') + 1) + "thigh";
    if (name == "head_cg") {
      // The head body's own centre of mass (its skin cells' mass distribution), not the
      // skeleton's estimate from the condyles (issue 22: that one lay 21 mm behind and 19 mm
      // below it): what the NBDL head data (at the head CG) and HIC refer to.
      const auto head = std::find_if(g.segments.begin(), g.segments.end(),
                                     [](const SegmentGeometry& s) { return s.name == "head"; });
      if (head == g.segments.end() || !(head->inertia.m > 0.0))
        throw std::logic_error("build_human: no head segment with mass for the head CG");
      g.landmarks.push_back(
          {name, seg, Vec3(head->joint_centre + head->axes * (head->inertia.h / head->inertia.m))});
      continue;
    }
    g.landmarks.push_back({name, seg, p});
  }
  add_belt_points(g, sk, mesh);
  // The chest deflection points (outputs chest.deflection.*): the four lateral thorax elements'
  // origins, at a THOR-50M's sensor positions.
  for (const char* e : {"upper_left", "upper_right", "lower_left", "lower_right"})
    g.landmarks.push_back({std::string("chest_") + e, std::string("thorax_") + e,
                           sk.joint.at(std::string("thorax_") + e)});
  h.model = build_model(g);

  // Skin attachment: each node on the segments of its weights, at its reference position.
  Data data(h.model);
  forward_kinematics(h.model, data, h.model.neutral_configuration());
  h.attachment.resize(mesh.nodes.size());
  for (size_t n = 0; n < mesh.nodes.size(); ++n) {
    NodeAttachment& at = h.attachment[n];
    double total = 0.0;
    for (const auto& [seg, w] : node_seg[n]) total += w;
    for (const auto& [seg, w] : node_seg[n]) {
      const int b = h.model.body_index(seg);
      const auto k = static_cast<size_t>(b);
      at.body.push_back(b);
      at.weight.push_back(w / total);
      at.local.push_back(data.R_base[k].transpose() * (mesh.nodes[n] - data.p_base[k]));
    }
  }
  blend_thorax_skin(h, mesh, data, md.thorax.blend_radius);
  h.skin = std::move(mesh);
  h.resistance = human_joint_resistance(h, md);
  return h;
}

}  // namespace hbm::body
