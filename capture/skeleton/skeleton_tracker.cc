#include "capture/skeleton/skeleton_tracker.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <utility>

namespace p25::capture {
namespace {

using V3 = std::array<double, 3>;

V3 Add(const V3& a, const V3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
V3 Sub(const V3& a, const V3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
V3 Mul(const V3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
double Dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double Norm(const V3& a) { return std::sqrt(Dot(a, a)); }
V3 Unit(const V3& a) {
  const double n = Norm(a);
  return n > 1e-12 ? Mul(a, 1.0 / n) : V3{0, 0, 0};
}
V3 Mid(const V3& a, const V3& b) { return Mul(Add(a, b), 0.5); }
// Moves a visible-surface point `depth` metres farther along its viewing ray.
V3 PushBack(const V3& p, double depth) { return Add(p, Mul(Unit(p), depth)); }

// Body proportions, as fractions of the stature (Winter, "Biomechanics and motor control of
// human movement", for the leg; arm and torso values follow the BVH skeletons, whose shoulder
// joints sit inside the shoulder: see docs/capture/skeleton.md).
constexpr double kAnkleArc = 0.100;  // foot extremity -> ankle, along the surface
constexpr double kShin = 0.246;      // ankle -> knee
constexpr double kThigh = 0.245;     // knee -> hip
constexpr double kWristArc = 0.050;  // hand extremity -> wrist
constexpr double kForearm = 0.125;   // wrist -> elbow
constexpr double kUpperArm = 0.160;  // elbow -> shoulder
// Surface arc from the head top over the face and body to the toe tip, standing.
constexpr double kHeadToToeArc = 1.0;
constexpr double kHeadCap = 0.11;           // head top -> lowest level of the head's cap
constexpr double kHeadDrop = 0.05;          // head centre -> Head joint (base of the skull)
constexpr double kPelvisRise = 0.035;       // hip line -> Pelvis
constexpr double kNeckDrop = 0.05;          // Head joint -> Neck
constexpr double kShoulderDrop = 0.012;     // Neck -> shoulder line
constexpr double kShoulderHalf = 0.095;     // half the shoulder joints' spacing
constexpr double kHipHalf = 0.043;          // half the hip joints' spacing
constexpr double kNeckToPelvis = 0.197;     // Neck -> Pelvis, vertical
constexpr double kTorsoDepthOffset = 0.07;  // torso surface -> its axis
constexpr double kFootLen = 0.10;           // ankle -> toe tip capsule
constexpr double kHandLen = 0.06;           // wrist -> hand capsule end
constexpr double kRadTorso = 0.10;          // radius of each of the two torso capsules at 1.75 m
constexpr double kTorsoHalfGap = 0.03;      // their axes' distance from the body's centre line
constexpr double kRadHead = 0.09;
constexpr double kUpperBackFrac = 0.47;  // UpperBack between Pelvis and Neck
// Fraction of a cylinder's radius by which its visible half's centroid lies in front of its axis
// (2/pi), and the part radii of an adult (m).
constexpr double kCyl = 0.64;
constexpr double kRadShin = 0.052, kRadThigh = 0.075, kRadFoot = 0.042;
constexpr double kRadForearm = 0.040, kRadUpperArm = 0.048, kRadHand = 0.036;
// The visible cap of an ellipsoid head: centroid 2/3 of the depth semi-axis in front.
constexpr double kHeadDepthOffset = 0.065;

enum Tip { kTipHead = 0, kTipLeftHand, kTipRightHand, kTipLeftFoot, kTipRightFoot };

struct Grid {
  int gw = 0, gh = 0, step = 1;
  std::vector<int32_t> node_of;  // per grid cell, -1 = none
  std::vector<V3> pts;           // per node
  std::vector<int32_t> cell;     // per node
  std::vector<float> z;          // per node (smoothed)
  std::vector<float> zraw;       // per node (as measured)
};

Grid BuildGrid(const Frame& f, const PersonBlob& blob, const SkeletonOptions& o) {
  Grid g;
  const int w = f.width(), h = f.height();
  g.step = std::max(1, o.grid_step);
  g.gw = (w + g.step - 1) / g.step;
  g.gh = (h + g.step - 1) / g.step;
  g.node_of.assign(size_t(g.gw) * g.gh, -1);
  const int r = std::max(0, o.smooth_radius);
  const int x0 = std::max(0, blob.x0 - r), x1 = std::min(w - 1, blob.x1 + r);
  const int y0 = std::max(0, blob.y0 - r), y1 = std::min(h - 1, blob.y1 + r);
  const int bw = x1 - x0 + 1, bh = y1 - y0 + 1;
  std::vector<float> zmask(size_t(bw) * bh, 0.f);
  for (int32_t a : blob.pixels) {
    const int u = a % w, v = a / w;
    zmask[size_t(v - y0) * bw + (u - x0)] = f.depth[a];
  }
  // Integral images of depth and count over the person's pixels.
  std::vector<double> S(size_t(bw + 1) * (bh + 1), 0.0), C(S.size(), 0.0);
  for (int y = 0; y < bh; ++y) {
    double rs = 0, rc = 0;
    for (int x = 0; x < bw; ++x) {
      const float z = zmask[size_t(y) * bw + x];
      rs += z;
      rc += z > 0;
      S[size_t(y + 1) * (bw + 1) + x + 1] = S[size_t(y) * (bw + 1) + x + 1] + rs;
      C[size_t(y + 1) * (bw + 1) + x + 1] = C[size_t(y) * (bw + 1) + x + 1] + rc;
    }
  }
  auto box = [&](const std::vector<double>& I, int xa, int ya, int xb, int yb) {
    return I[size_t(yb + 1) * (bw + 1) + xb + 1] - I[size_t(ya) * (bw + 1) + xb + 1] -
           I[size_t(yb + 1) * (bw + 1) + xa] + I[size_t(ya) * (bw + 1) + xa];
  };
  const Intrinsics& k = f.intrinsics;
  const int gu0 = (blob.x0 + g.step - 1) / g.step, gv0 = (blob.y0 + g.step - 1) / g.step;
  for (int gv = gv0; gv * g.step <= blob.y1; ++gv) {
    for (int gu = gu0; gu * g.step <= blob.x1; ++gu) {
      const int u = gu * g.step, v = gv * g.step;
      const float z0 = zmask[size_t(v - y0) * bw + (u - x0)];
      if (z0 <= 0) continue;
      const int xa = std::max(0, u - x0 - r), xb = std::min(bw - 1, u - x0 + r);
      const int ya = std::max(0, v - y0 - r), yb = std::min(bh - 1, v - y0 + r);
      const double cnt = box(C, xa, ya, xb, yb);
      double z = cnt > 0 ? box(S, xa, ya, xb, yb) / cnt : z0;
      // Keep the smoothing within one surface: fall back to the raw value across a jump.
      if (std::fabs(z - z0) > 0.05) z = z0;
      g.node_of[size_t(gv) * g.gw + gu] = int32_t(g.pts.size());
      g.pts.push_back({(u - k.cx) * z / k.fx, (v - k.cy) * z / k.fy, z});
      g.cell.push_back(gv * g.gw + gu);
      g.z.push_back(float(z));
      g.zraw.push_back(z0);
    }
  }
  return g;
}

// Multi-source Dijkstra on the grid's 8-neighbourhood. The cost of an edge is its 3-D length,
// plus `penalty` when the measured depths jump (an occlusion boundary: a limb in front of or
// beside the torso, a knee in front of its shin), so that shortest paths follow the body's
// surface; `len` receives the unpenalised 3-D length of each node's cheapest path (the arc length
// joints are placed by). `cost` holds the initial costs (infinity = not a source).
void Geodesic(const Grid& g, const SkeletonOptions& o, std::vector<float>* cost,
              std::vector<float>* len) {
  using Item = std::pair<float, int32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
  len->assign(cost->size(), std::numeric_limits<float>::infinity());
  for (size_t i = 0; i < cost->size(); ++i) {
    if ((*cost)[i] < std::numeric_limits<float>::infinity()) {
      q.push({(*cost)[i], int32_t(i)});
      (*len)[i] = 0;
    }
  }
  static const int kN[8][2] = {{1, 0}, {-1, 0}, {0, 1},  {0, -1},
                               {1, 1}, {-1, 1}, {1, -1}, {-1, -1}};
  const float penalty = float(o.jump_penalty);
  while (!q.empty()) {
    const auto [d, a] = q.top();
    q.pop();
    if (d > (*cost)[a]) continue;
    const int gu = g.cell[a] % g.gw, gv = g.cell[a] / g.gw;
    const float za = g.zraw[a];
    const float jump = float(o.geodesic_jump_abs + o.geodesic_jump_z2 * za * za);
    for (const auto& n : kN) {
      const int uu = gu + n[0], vv = gv + n[1];
      if (uu < 0 || vv < 0 || uu >= g.gw || vv >= g.gh) continue;
      const int32_t b = g.node_of[size_t(vv) * g.gw + uu];
      if (b < 0) continue;
      const float l = float(Norm(Sub(g.pts[a], g.pts[b])));
      const float nd = d + l + (std::fabs(g.zraw[b] - za) > jump ? penalty : 0.f);
      if (nd < (*cost)[b]) {
        (*cost)[b] = nd;
        (*len)[b] = (*len)[a] + l;
        q.push({nd, b});
      }
    }
  }
}

struct Extremity {
  int32_t node = -1;
  V3 p{0, 0, 0};
  std::vector<float> cost;  // geodesic cost from the extremity
  std::vector<float> dist;  // arc length of that path
  double from_centre = 0;   // arc length from the centre
};

// Centroid of the nodes at geodesic distance s (+- hw) from the extremity that lie within
// `corridor` of a shortest path between it and the centre. False when there are none.
bool LevelCentroid(const Extremity& e, const std::vector<float>& dc, const Grid& g, double s,
                   double hw, double corridor, V3* out) {
  V3 sum{0, 0, 0};
  int n = 0;
  const float lim = float(e.from_centre + corridor);
  for (size_t i = 0; i < g.pts.size(); ++i) {
    const float de = e.dist[i];
    if (std::fabs(de - s) > hw || de + dc[i] > lim) continue;
    sum = Add(sum, g.pts[i]);
    ++n;
  }
  if (n == 0) return false;
  *out = Mul(sum, 1.0 / n);
  return true;
}

// Joint positions along one limb: distal (ankle/wrist), middle (knee/elbow), proximal (hip/
// shoulder). False when a cross-section is missing.
bool Limb(const Extremity& e, const std::vector<float>& dc, const Grid& g, const SkeletonOptions& o,
          double H, double spacing, bool leg, V3* distal, V3* middle, V3* proximal) {
  const double hw = std::max(o.level_half_width, 0.75 * spacing);
  const double a0 = (leg ? kAnkleArc : kWristArc) * H;
  const double l1 = (leg ? kShin : kForearm) * H;
  const double l2 = (leg ? kThigh : kUpperArm) * H;
  const double r0 = leg ? kRadFoot : kRadHand;
  const double r1 = leg ? kRadShin : kRadForearm;
  const double r2 = leg ? kRadThigh : kRadUpperArm;
  V3 c0, c1, c2;
  if (!LevelCentroid(e, dc, g, a0, hw, o.corridor, &c0)) return false;
  if (!LevelCentroid(e, dc, g, a0 + l1, hw, o.corridor, &c1)) return false;
  if (!LevelCentroid(e, dc, g, a0 + l1 + 0.5 * l2, hw, o.corridor, &c2)) return false;
  *distal = PushBack(c0, kCyl * 0.5 * (r0 + r1));
  *middle = PushBack(c1, kCyl * 0.5 * (r1 + r2));
  const V3 mid2 = PushBack(c2, kCyl * r2);
  *proximal = Add(*middle, Mul(Unit(Sub(mid2, *middle)), l2));
  return true;
}

}  // namespace

const std::array<const char*, kJointCount>& JointNames() {
  static const std::array<const char*, kJointCount> kNames = {
      "Pelvis",     "LeftHip",   "LeftKnee",     "LeftFoot",  "RightHip", "RightKnee",
      "RightFoot",  "UpperBack", "LeftUpperArm", "LeftElbow", "LeftHand", "RightUpperArm",
      "RightElbow", "RightHand", "Neck",         "Head"};
  return kNames;
}

const std::array<int, kJointCount>& JointParents() {
  static const std::array<int, kJointCount> kParents = {-1, 0, 1, 2, 0,  4,  5, 0,
                                                        7,  8, 9, 7, 11, 12, 7, 14};
  return kParents;
}

SkeletonTracker::SkeletonTracker(SkeletonOptions options) : opt_(std::move(options)) {}

StatusOr<Joints16> SkeletonTracker::Process(const Frame& frame) {
  P25_RETURN_IF_ERROR(frame.Validate("skeleton: frame " + std::to_string(frame.index)));
  if (frames_ == 0) {
    width_ = frame.width();
    height_ = frame.height();
  } else if (frame.width() != width_ || frame.height() != height_) {
    return InvalidArgumentError("skeleton: frame " + std::to_string(frame.index) + " is " +
                                std::to_string(frame.width()) + "x" +
                                std::to_string(frame.height()) + ", the sequence began at " +
                                std::to_string(width_) + "x" + std::to_string(height_));
  }
  const double dt = frames_ > 0 ? std::max(1e-3, frame.timestamp - last_time_) : 1.0 / 30;
  // Planes: found once and re-checked every frame (a static camera keeps them).
  bool replan = !planes_known_;
  if (planes_known_) {
    for (const Plane& p : planes_) {
      if (PlaneSupport(frame, p, opt_.people) < 0.5 * p.inlier_fraction) replan = true;
    }
  }
  if (replan) {
    P25_ASSIGN_OR_RETURN(planes_, FindPlanes(frame, opt_.people));  // validates again; rare
    planes_known_ = true;
  }
  P25_ASSIGN_OR_RETURN(people_, FindPeopleInValidFrame(frame, planes_, opt_.people));
  ++frames_;
  last_time_ = frame.timestamp;

  Joints16 out = last_;
  out.timestamp = frame.timestamp;
  out.frame_index = frame.index;
  out.person_found = false;
  out.confidence.fill(0.f);
  if (people_.people.empty()) {
    last_ = out;
    return out;
  }
  // The person: nearest to the previous pelvis, else the largest.
  size_t pick = 0;
  if (have_last_) {
    double best = 1e30;
    for (size_t i = 0; i < people_.people.size(); ++i) {
      const double d = Norm(Sub(people_.people[i].centroid, last_.cam[kPelvis]));
      if (d < best) {
        best = d;
        pick = i;
      }
    }
  }
  const PersonBlob& blob = people_.people[pick];
  // Until the first stature measurement, the person's height (upright) is the scale.
  const double H0 = heights_.empty() ? std::max(blob.height, 1.0) : stature_;
  const V3 up = people_.up;
  // Lateral axis: camera x made perpendicular to up (the subject's left when facing us).
  V3 side = Unit(Sub(V3{1, 0, 0}, Mul(up, up[0])));

  Grid g = BuildGrid(frame, blob, opt_);
  if (g.pts.size() < 50) {
    last_ = out;
    return out;
  }
  // Centre: the node nearest to the centroid of the person.
  V3 cen{0, 0, 0};
  for (const V3& p : g.pts) cen = Add(cen, p);
  cen = Mul(cen, 1.0 / double(g.pts.size()));
  int32_t centre = 0;
  {
    double best = 1e30;
    for (size_t i = 0; i < g.pts.size(); ++i) {
      const double d = Norm(Sub(g.pts[i], cen));
      if (d < best) {
        best = d;
        centre = int32_t(i);
      }
    }
  }
  // Grid spacing at the person's distance.
  const double spacing = g.step * g.pts[centre][2] / frame.intrinsics.fx;
  const float kInf = std::numeric_limits<float>::infinity();
  std::vector<float> cc(g.pts.size(), kInf), dc;
  cc[centre] = 0;
  Geodesic(g, opt_, &cc, &dc);
  // Successive geodesic maxima.
  std::vector<Extremity> ext;
  std::vector<float> gmin = cc;
  for (int k = 0; k < opt_.max_extremities; ++k) {
    int32_t best = -1;
    float bd = float(opt_.min_extremity_fraction * H0);
    for (size_t i = 0; i < gmin.size(); ++i) {
      if (gmin[i] < kInf && gmin[i] > bd && dc[i] > opt_.min_extremity_fraction * H0) {
        bd = gmin[i];
        best = int32_t(i);
      }
    }
    if (best < 0) break;
    Extremity e;
    e.node = best;
    e.p = g.pts[best];
    e.from_centre = dc[best];
    e.cost.assign(g.pts.size(), kInf);
    e.cost[best] = 0;
    Geodesic(g, opt_, &e.cost, &e.dist);
    for (size_t i = 0; i < gmin.size(); ++i) gmin[i] = std::min(gmin[i], e.cost[i]);
    ext.push_back(std::move(e));
  }
  // Assign extremities to head, hands and feet.
  std::array<int, 5> role;
  role.fill(-1);
  const double hc = Dot(g.pts[centre], up);
  bool matched = false;
  if (have_last_) {
    // Match to the predicted tips: brute force over assignments (at most 6 extremities, 5 roles).
    std::array<V3, 5> pred;
    int nvalid = 0;
    for (int r = 0; r < 5; ++r) {
      pred[r] = Add(tips_[r].p, Mul(tips_[r].vel, dt));
      nvalid += tips_[r].valid;
    }
    if (nvalid == 5) {
      double best = 1e30;
      std::array<int, 5> cur;
      std::function<void(int, double, unsigned)> rec = [&](int r, double cost, unsigned used) {
        if (cost >= best) return;
        if (r == 5) {
          best = cost;
          role = cur;
          return;
        }
        // Leaving a role empty costs the gate.
        cur[r] = -1;
        rec(r + 1, cost + opt_.match_gate, used);
        for (size_t i = 0; i < ext.size(); ++i) {
          if (used & (1u << i)) continue;
          const double d = Norm(Sub(ext[i].p, pred[r]));
          if (d > opt_.match_gate) continue;
          cur[r] = int(i);
          rec(r + 1, cost + d, used | (1u << i));
        }
      };
      rec(0, 0.0, 0u);
      matched = true;
    }
  }
  if (!matched) {
    // Rules: head = highest extremity near the body's vertical axis; feet = two lowest below the
    // centre; hands = the rest; left = larger lateral coordinate (person facing the camera).
    std::vector<int> order(ext.size());
    for (size_t i = 0; i < ext.size(); ++i) order[i] = int(i);
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return Dot(ext[a].p, up) > Dot(ext[b].p, up); });
    for (int i : order) {
      const double lat = std::fabs(Dot(Sub(ext[i].p, g.pts[centre]), side));
      if (Dot(ext[i].p, up) > hc + 0.2 * H0 && lat < 0.12 * H0) {
        role[kTipHead] = i;
        break;
      }
    }
    std::vector<int> feet, hands;
    for (auto it = order.rbegin(); it != order.rend(); ++it) {
      if (*it == role[kTipHead]) continue;
      if (feet.size() < 2 && Dot(ext[*it].p, up) < hc - 0.15 * H0) {
        feet.push_back(*it);
      } else {
        hands.push_back(*it);
      }
    }
    auto lr = [&](std::vector<int>& v, int left_role, int right_role) {
      if (v.size() > 2) v.resize(2);  // keep the farthest two below
      if (v.size() == 2) {
        const bool first_left = Dot(ext[v[0]].p, side) > Dot(ext[v[1]].p, side);
        role[left_role] = first_left ? v[0] : v[1];
        role[right_role] = first_left ? v[1] : v[0];
      } else if (v.size() == 1) {
        role[Dot(Sub(ext[v[0]].p, g.pts[centre]), side) > 0 ? left_role : right_role] = v[0];
      }
    };
    // Hands: the two with the largest geodesic distance from the centre.
    std::sort(hands.begin(), hands.end(),
              [&](int a, int b) { return ext[a].from_centre > ext[b].from_centre; });
    lr(feet, kTipLeftFoot, kTipRightFoot);
    lr(hands, kTipLeftHand, kTipRightHand);
  }

  // Stature from the surface arc head top -> centre -> farther foot (pose-independent, unlike the
  // height of a crouching or jumping person): median over the first frames.
  if (role[kTipHead] >= 0 && (role[kTipLeftFoot] >= 0 || role[kTipRightFoot] >= 0) &&
      int(heights_.size()) < opt_.stature_frames) {
    double arc = 0;
    for (int f : {kTipLeftFoot, kTipRightFoot}) {
      if (role[f] >= 0) arc = std::max(arc, double(ext[role[kTipHead]].dist[ext[role[f]].node]));
    }
    heights_.push_back(arc / kHeadToToeArc);
    std::vector<double> sv = heights_;
    std::nth_element(sv.begin(), sv.begin() + sv.size() / 2, sv.end());
    stature_ = sv[sv.size() / 2];
  }
  const double H = stature_;
  extremities_.clear();
  for (const Extremity& e : ext) extremities_.push_back(e.p);
  roles_ = role;
  geodesic_.resize(g.pts.size());
  for (size_t i = 0; i < g.pts.size(); ++i) {
    const int gu = g.cell[i] % g.gw, gv = g.cell[i] / g.gw;
    geodesic_[i] = {int32_t(gv * g.step * frame.width() + gu * g.step), cc[i]};
  }
  // Joints from the assigned limbs.
  std::array<V3, kJointCount> J = last_.cam;
  std::array<float, kJointCount> conf{};
  auto predicted = [&](int j) {
    J[j] = have_last_ ? last_.cam[j] : cen;
    conf[j] = have_last_ ? 0.5f : 0.f;
  };
  struct LimbDef {
    int tip, distal, middle, proximal;
    bool leg;
  };
  static const LimbDef kLimbs[4] = {
      {kTipLeftFoot, kLeftFoot, kLeftKnee, kLeftHip, true},
      {kTipRightFoot, kRightFoot, kRightKnee, kRightHip, true},
      {kTipLeftHand, kLeftHand, kLeftElbow, kLeftUpperArm, false},
      {kTipRightHand, kRightHand, kRightElbow, kRightUpperArm, false}};
  for (const LimbDef& L : kLimbs) {
    V3 a, b, c;
    if (role[L.tip] >= 0 && Limb(ext[role[L.tip]], dc, g, opt_, H, spacing, L.leg, &a, &b, &c)) {
      J[L.distal] = a;
      J[L.middle] = b;
      J[L.proximal] = c;
      conf[L.distal] = conf[L.middle] = conf[L.proximal] = 1.f;
    } else {
      predicted(L.distal);
      predicted(L.middle);
      predicted(L.proximal);
    }
  }
  if (!have_last_) {
    // Nothing to predict from: a standing rest pose around the centre for missing limbs.
    const V3 down = Mul(up, -1);
    const V3 base = Add(cen, Mul(up, -0.02 * H));
    const V3 pos[6][3] = {
        {Add(base, Mul(side, 0.05 * H)), Add(Add(base, Mul(side, 0.05 * H)), Mul(down, kThigh * H)),
         Add(Add(base, Mul(side, 0.05 * H)), Mul(down, (kThigh + kShin) * H))},
        {Add(base, Mul(side, -0.05 * H)),
         Add(Add(base, Mul(side, -0.05 * H)), Mul(down, kThigh * H)),
         Add(Add(base, Mul(side, -0.05 * H)), Mul(down, (kThigh + kShin) * H))},
        {},
        {},
        {},
        {}};
    (void)pos;
    if (conf[kLeftHip] == 0.f) {
      J[kLeftHip] = pos[0][0];
      J[kLeftKnee] = pos[0][1];
      J[kLeftFoot] = pos[0][2];
    }
    if (conf[kRightHip] == 0.f) {
      J[kRightHip] = pos[1][0];
      J[kRightKnee] = pos[1][1];
      J[kRightFoot] = pos[1][2];
    }
    const V3 sh = Add(base, Mul(up, 0.27 * H));
    for (int s = 0; s < 2; ++s) {
      const double sg = s == 0 ? 1 : -1;
      const int u = s == 0 ? kLeftUpperArm : kRightUpperArm;
      if (conf[u] != 0.f) continue;
      J[u] = Add(sh, Mul(side, sg * 0.1 * H));
      J[u + 1] = Add(J[u], Mul(down, kUpperArm * H));
      J[u + 2] = Add(J[u + 1], Mul(down, kForearm * H));
    }
  }
  // Head: centre of the cap below the head top, then down to the base of the skull.
  V3 head_centre{0, 0, 0};
  bool head_centre_ok = false;
  if (role[kTipHead] >= 0) {
    const Extremity& e = ext[role[kTipHead]];
    V3 sum{0, 0, 0};
    int n = 0;
    for (size_t i = 0; i < g.pts.size(); ++i) {
      if (e.dist[i] < kHeadCap * H) {
        sum = Add(sum, g.pts[i]);
        ++n;
      }
    }
    head_centre = PushBack(Mul(sum, 1.0 / std::max(1, n)), kHeadDepthOffset);
    head_centre_ok = true;
    J[kHead] = Sub(head_centre, Mul(up, kHeadDrop * H));
    conf[kHead] = 1.f;
  } else {
    predicted(kHead);
  }
  // Torso joints from the head and the hips: the neck below the head, the shoulders beside it
  // (across the body's lateral axis, from the hip line when both legs were measured).
  // The person is taken to face the camera: the lateral axis is the camera's x made level.
  const V3 lateral = side;
  J[kPelvis] = Add(Mid(J[kLeftHip], J[kRightHip]), Mul(up, kPelvisRise * H));
  if (opt_.pelvis_from_torso && conf[kHead] == 1.f) {
    // The torso below the neck: the centroid of the points in a band around the pelvis' level
    // and near the neck's lateral position, pushed back by the torso's half depth.
    const V3 neck = Sub(J[kHead], Mul(up, kNeckDrop * H));
    const double level = Dot(neck, up) - kNeckToPelvis * H;
    V3 sum{0, 0, 0};
    int n = 0;
    for (const V3& p : g.pts) {
      if (std::fabs(Dot(p, up) - level) > 0.03 * H) continue;
      if (std::fabs(Dot(Sub(p, neck), side)) > 0.07 * H) continue;
      sum = Add(sum, p);
      ++n;
    }
    if (n > 10) {
      V3 c = PushBack(Mul(sum, 1.0 / n), kTorsoDepthOffset);
      c = Add(c, Mul(up, level - Dot(c, up)));
      J[kPelvis] = c;
      conf[kLeftHip] = conf[kRightHip] = 1.f;
    }
  }
  J[kLeftHip] = Add(Sub(J[kPelvis], Mul(up, kPelvisRise * H)), Mul(lateral, kHipHalf * H));
  J[kRightHip] = Sub(Sub(J[kPelvis], Mul(up, kPelvisRise * H)), Mul(lateral, kHipHalf * H));
  J[kNeck] = Sub(J[kHead], Mul(up, kNeckDrop * H));
  J[kLeftUpperArm] =
      Add(Sub(J[kNeck], Mul(up, kShoulderDrop * H)), Mul(lateral, kShoulderHalf * H));
  J[kRightUpperArm] =
      Sub(Sub(J[kNeck], Mul(up, kShoulderDrop * H)), Mul(lateral, kShoulderHalf * H));
  conf[kPelvis] = std::min(conf[kLeftHip], conf[kRightHip]);
  conf[kNeck] = conf[kLeftUpperArm] = conf[kRightUpperArm] = conf[kHead];
  if (have_last_ && role[kTipHead] < 0) J[kHead] = last_.cam[kHead];

  // Articulated capsule fit of the four limbs, anchored at the hips and shoulders and started
  // from the previous frame's joints (or this frame's heuristic ones): the person's points are
  // assigned to the nearest capsule (torso, head, 3 bones per limb), each bone's points are moved
  // back along their rays by the bone's radius (onto its axis) and the bone turns about its
  // proximal joint to the principal direction of those points. Lengths come from the stature.
  if (opt_.fit_iterations > 0) {
    struct Bone {
      int from, to;  // joint indices (to = -1: the hand or foot end, not a tracked joint)
      double length, radius;
    };
    struct Chain {
      int root;
      Bone bones[3];
    };
    const Chain chains[4] = {{kLeftHip,
                              {{kLeftHip, kLeftKnee, kThigh * H, kRadThigh},
                               {kLeftKnee, kLeftFoot, kShin * H, kRadShin},
                               {kLeftFoot, -1, kFootLen * H, kRadFoot}}},
                             {kRightHip,
                              {{kRightHip, kRightKnee, kThigh * H, kRadThigh},
                               {kRightKnee, kRightFoot, kShin * H, kRadShin},
                               {kRightFoot, -1, kFootLen * H, kRadFoot}}},
                             {kLeftUpperArm,
                              {{kLeftUpperArm, kLeftElbow, kUpperArm * H, kRadUpperArm},
                               {kLeftElbow, kLeftHand, kForearm * H, kRadForearm},
                               {kLeftHand, -1, kHandLen * H, kRadHand}}},
                             {kRightUpperArm,
                              {{kRightUpperArm, kRightElbow, kUpperArm * H, kRadUpperArm},
                               {kRightElbow, kRightHand, kForearm * H, kRadForearm},
                               {kRightHand, -1, kHandLen * H, kRadHand}}}};
    // Four starts per chain: the previous frame's pose (relative to the chain's root), this
    // frame's heuristic joints, the limb hanging straight down, and the upper bone down with the
    // lower one towards the camera (arms only: forearms raised in front of the body); each is
    // fitted and the chain keeps the best-scoring one.
    constexpr int kStarts = 4;
    std::array<std::array<V3, kJointCount>, kStarts> Js;
    std::array<std::array<V3, 4>, kStarts> ends_s;
    Js.fill(J);
    for (int c = 0; c < 4; ++c) {
      const Chain& ch = chains[c];
      for (int start = 0; start < kStarts; ++start) {
        std::array<V3, kJointCount>& JJ = Js[start];
        const bool from_last = start == 0 && have_last_;
        std::array<V3, 2> dirs;
        for (int k = 0; k < 2; ++k) {
          const Bone& bn = ch.bones[k];
          V3 d = from_last ? Sub(last_.cam[bn.to], last_.cam[bn.from]) : Sub(J[bn.to], J[bn.from]);
          if (start == 2 || (start == 3 && k == 0) || Norm(d) < 1e-6) d = Mul(up, -1);
          if (start == 3 && k == 1 && c >= 2) d = Add(Mul(Unit(J[ch.root]), -1.0), Mul(up, -0.3));
          dirs[k] = Unit(d);
        }
        // Feet point down and towards the camera, hands continue the forearm.
        V3 ed = c < 2 ? Unit(Add(Mul(up, -0.3), Mul(Unit(J[ch.root]), -1.0))) : dirs[1];
        if (from_last && last_end_valid_) ed = last_end_dir_[c];
        ends_s[start][c] = ed;
        JJ[ch.bones[0].to] = Add(JJ[ch.root], Mul(dirs[0], ch.bones[0].length));
        JJ[ch.bones[1].to] = Add(JJ[ch.bones[0].to], Mul(dirs[1], ch.bones[1].length));
      }
    }
    // Person mask (full resolution) for the free-space score.
    std::vector<uint8_t> mask(frame.pixels(), 0);
    for (int32_t px : blob.pixels) mask[px] = 1;
    auto seg_dist = [](const V3& p, const V3& a, const V3& b) {
      const V3 ab = Sub(b, a);
      const double l2 = Dot(ab, ab);
      double t = l2 > 0 ? Dot(Sub(p, a), ab) / l2 : 0;
      t = std::clamp(t, 0.0, 1.0);
      return Norm(Sub(p, Add(a, Mul(ab, t))));
    };
    std::vector<int> owner(g.pts.size());
    std::vector<float> resid(g.pts.size());
    // Fits all chains from J / end_dir; score[c] = points explained by chain c minus a penalty
    // per axis sample that projects off the person or in front of nothing (free space).
    auto fit = [&](std::array<V3, kJointCount>& J, std::array<V3, 4>& end_dir,
                   std::array<double, 4>* score) {
      std::array<double, 4> gain{};
      // The last pass only scores.
      for (int it = 0; it <= opt_.fit_iterations; ++it) {
        const bool scoring = it == opt_.fit_iterations;
        const double assign_tol =
            it == 0 ? opt_.fit_first_assign_distance : opt_.fit_assign_distance;
        // Capsules: 0 torso, 1 head, 2 + 3c + k bone k of chain c.
        // 14: the torso's second capsule; the torso is two parallel capsules side by side, as
        // wide as the body and about as deep as a limb is long.
        V3 ends[15][2];
        double rad[15];
        const V3 toff = Mul(lateral, kTorsoHalfGap * H);
        ends[0][0] = Add(J[kPelvis], toff);
        ends[0][1] = Add(J[kNeck], toff);
        ends[14][0] = Sub(J[kPelvis], toff);
        ends[14][1] = Sub(J[kNeck], toff);
        rad[0] = rad[14] = kRadTorso * H / 1.75;
        ends[1][0] = J[kHead];
        ends[1][1] = head_centre_ok ? head_centre : J[kHead];
        rad[1] = kRadHead;
        for (int c = 0; c < 4; ++c) {
          for (int k = 0; k < 3; ++k) {
            const Bone& bn = chains[c].bones[k];
            ends[2 + 3 * c + k][0] = J[bn.from];
            ends[2 + 3 * c + k][1] =
                bn.to >= 0 ? J[bn.to] : Add(J[bn.from], Mul(end_dir[c], bn.length));
            rad[2 + 3 * c + k] = bn.radius;
          }
        }
        // Boxes around the capsules (plus the assignment distance): a point outside one is
        // farther than assign_tol from it.
        double box[15][6];
        for (int k = 0; k < 15; ++k) {
          for (int a = 0; a < 3; ++a) {
            const double m = rad[k] + assign_tol;
            box[k][2 * a] = std::min(ends[k][0][a], ends[k][1][a]) - m;
            box[k][2 * a + 1] = std::max(ends[k][0][a], ends[k][1][a]) + m;
          }
        }
        for (size_t i = 0; i < g.pts.size(); ++i) {
          int best = -1;
          double bd = assign_tol;
          double dk[15];
          const V3& pt = g.pts[i];
          for (int k = 0; k < 15; ++k) {
            if (pt[0] < box[k][0] || pt[0] > box[k][1] || pt[1] < box[k][2] || pt[1] > box[k][3] ||
                pt[2] < box[k][4] || pt[2] > box[k][5]) {
              dk[k] = 1e30;
              continue;
            }
            const double d = seg_dist(pt, ends[k][0], ends[k][1]) - rad[k];
            dk[k] = d;
            if (d < bd) {
              bd = d;
              best = k;
            }
          }
          owner[i] = best;
          resid[i] = float(std::max(0.0, bd));
          if (scoring) {
            // What chain c adds: how much closer it brings the point than every other capsule.
            for (int c = 0; c < 4; ++c) {
              double dc_min = 1e30, do_min = assign_tol;
              for (int k = 0; k < 15; ++k) {
                if (k >= 2 + 3 * c && k < 5 + 3 * c) {
                  dc_min = std::min(dc_min, dk[k]);
                } else {
                  do_min = std::min(do_min, dk[k]);
                }
              }
              gain[c] += std::max(0.0, do_min - std::max(0.0, dc_min)) / assign_tol;
            }
          }
        }
        if (scoring) break;
        for (int c = 0; c < 4; ++c) {
          for (int k = 0; k < 3; ++k) {
            const Bone& bn = chains[c].bones[k];
            const int cap = 2 + 3 * c + k;
            const V3 A = J[bn.from];
            Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
            Eigen::Vector3d mean(0, 0, 0);
            int n = 0;
            for (size_t i = 0; i < g.pts.size(); ++i) {
              if (owner[i] != cap) continue;
              const V3 q = Sub(PushBack(g.pts[i], bn.radius), A);
              const Eigen::Vector3d e(q[0], q[1], q[2]);
              M += e * e.transpose();
              mean += e;
              ++n;
            }
            V3 dir;
            if (n < opt_.fit_min_points) {
              dir = bn.to >= 0 ? Unit(Sub(J[bn.to], A)) : end_dir[c];
            } else {
              Eigen::Vector3d v = mean;
              if (!opt_.fit_mean_direction) {
                Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(M);
                v = es.eigenvectors().col(2);
                if (v.dot(mean) < 0) v = -v;
              }
              dir = Unit(V3{v.x(), v.y(), v.z()});
              // At most fit_max_turn_deg per iteration away from the current direction.
              const V3 cur = bn.to >= 0 ? Unit(Sub(J[bn.to], A)) : end_dir[c];
              const double cosang = std::clamp(Dot(cur, dir), -1.0, 1.0);
              const double maxang = opt_.fit_max_turn_deg * M_PI / 180.0;
              if (std::acos(cosang) > maxang) {
                const V3 perp = Unit(Sub(dir, Mul(cur, cosang)));
                dir = Add(Mul(cur, std::cos(maxang)), Mul(perp, std::sin(maxang)));
              }
            }
            if (bn.to >= 0) {
              const V3 old = J[bn.to];
              J[bn.to] = Add(A, Mul(dir, bn.length));
              // Carry the rest of the chain along.
              const V3 shift = Sub(J[bn.to], old);
              if (k == 0) J[chains[c].bones[1].to] = Add(J[chains[c].bones[1].to], shift);
            } else {
              end_dir[c] = dir;
            }
          }
        }
      }
      for (int c = 0; c < 4; ++c) {
        double sc = gain[c];
        for (int k = 0; k < 3; ++k) {
          const Bone& bn = chains[c].bones[k];
          const V3 A = J[bn.from];
          const V3 B = bn.to >= 0 ? J[bn.to] : Add(A, Mul(end_dir[c], bn.length));
          for (int t = 1; t <= 4; ++t) {
            const V3 q = Add(A, Mul(Sub(B, A), t / 4.0));
            // Two limbs cannot share the same space: a sample inside another chain's capsule
            // (the back leg fitted onto the front one) costs the same as free space.
            for (int c2 = 0; c2 < 4; ++c2) {
              if (c2 == c) continue;
              bool inside = false;
              for (int k2 = 0; k2 < 3 && !inside; ++k2) {
                const Bone& b2 = chains[c2].bones[k2];
                const V3 A2 = J[b2.from];
                const V3 B2 = b2.to >= 0 ? J[b2.to] : Add(A2, Mul(end_dir[c2], b2.length));
                inside =
                    seg_dist(q, A2, B2) < opt_.fit_collision_fraction * (bn.radius + b2.radius);
              }
              if (inside && !(k == 0 && t == 1 && c2 / 2 == c / 2))
                sc -= opt_.fit_free_space_penalty;
            }
            if (q[2] <= 0.1) {
              sc -= opt_.fit_free_space_penalty;
              continue;
            }
            const int u = int(std::lround(q[0] / q[2] * frame.intrinsics.fx + frame.intrinsics.cx));
            const int v = int(std::lround(q[1] / q[2] * frame.intrinsics.fy + frame.intrinsics.cy));
            if (u < 0 || v < 0 || u >= frame.width() || v >= frame.height()) {
              sc -= opt_.fit_free_space_penalty;
              continue;
            }
            const size_t px = size_t(v) * frame.width() + u;
            const float zo = frame.depth[px];
            // Off the person where a reading exists (a missing reading may hide the limb), or a
            // surface seen behind the bone's front.
            if ((!mask[px] && zo > 0) || (mask[px] && zo > q[2] + bn.radius + 0.05)) {
              sc -= opt_.fit_free_space_penalty;
            } else if (mask[px] && zo > 0 && zo < q[2] - opt_.fit_hidden_depth) {
              sc -= opt_.fit_hidden_penalty;  // hidden behind the person: possible, less likely
            }
          }
        }
        (*score)[c] = sc;
      }
    };
    std::array<std::array<double, 4>, kStarts> scores{};
    for (int start = 0; start < kStarts; ++start) fit(Js[start], ends_s[start], &scores[start]);
    std::array<V3, 4> end_dir;
    for (int c = 0; c < 4; ++c) {
      int bs = 0;
      for (int start = 1; start < kStarts; ++start) {
        if (scores[start][c] > scores[bs][c]) bs = start;
      }
      const std::array<V3, kJointCount>& src = Js[bs];
      end_dir[c] = ends_s[bs][c];
      for (int k = 0; k < 2; ++k) J[chains[c].bones[k].to] = src[chains[c].bones[k].to];
      conf[chains[c].bones[0].to] = conf[chains[c].bones[1].to] = 1.f;
    }
    last_end_dir_ = end_dir;
    last_end_valid_ = true;
  }
  J[kUpperBack] = Add(J[kPelvis], Mul(Sub(J[kNeck], J[kPelvis]), kUpperBackFrac));
  conf[kUpperBack] = std::min(conf[kPelvis], conf[kNeck]);

  // One-euro filter on the output only: the tracker's own state (the next frame's start) stays
  // unfiltered, so that the filter's lag does not feed back into the fit.
  std::array<V3, kJointCount> F = J;
  if (opt_.euro_min_cutoff > 0 && have_last_) {
    auto alpha = [&](double cutoff) {
      const double tau = 1.0 / (2 * M_PI * cutoff);
      return 1.0 / (1.0 + tau / dt);
    };
    const double ad = alpha(opt_.euro_d_cutoff);
    for (int j = 0; j < kJointCount; ++j) {
      for (int c = 0; c < 3; ++c) {
        const double dx = (J[j][c] - euro_x_[j][c]) / dt;
        euro_dx_[j][c] = euro_dx_[j][c] + ad * (dx - euro_dx_[j][c]);
        const double cutoff = opt_.euro_min_cutoff + opt_.euro_beta * std::fabs(euro_dx_[j][c]);
        euro_x_[j][c] = euro_x_[j][c] + alpha(cutoff) * (J[j][c] - euro_x_[j][c]);
        F[j][c] = euro_x_[j][c];
      }
    }
  } else {
    euro_x_ = J;
    for (auto& v : euro_dx_) v = {0, 0, 0};
  }

  // Tips for the next frame's matching.
  for (int r = 0; r < 5; ++r) {
    if (role[r] >= 0) {
      const V3 p = ext[role[r]].p;
      tips_[r].vel = tips_[r].valid ? Mul(Sub(p, tips_[r].p), 1.0 / dt) : V3{0, 0, 0};
      // Damp the velocity: extremities jump between nearby surface points.
      tips_[r].vel = Mul(tips_[r].vel, 0.5);
      tips_[r].p = p;
      tips_[r].valid = true;
    } else if (tips_[r].valid) {
      tips_[r].p = Add(tips_[r].p, Mul(tips_[r].vel, dt));
    } else {
      static const int kTipJoint[5] = {kHead, kLeftHand, kRightHand, kLeftFoot, kRightFoot};
      tips_[r].p = J[kTipJoint[r]];
      tips_[r].valid = true;
    }
  }
  out.cam = J;
  out.confidence = conf;
  out.person_found = true;
  last_ = out;
  have_last_ = true;
  out.cam = F;
  return out;
}

}  // namespace p25::capture
