// The depth body tracker: segmentation of the nearest person, per-pixel parts, per-part mean
// shift, confidence and smoothing (tracker.hpp says what each step is for).

#include <engine/bodytrack/tracker.hpp>

#include <engine/core/fs.hpp>

#include <algorithm>
#include <deque>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

namespace engine::bodytrack {
namespace {

using core::ErrorCode;
using core::fail;

struct Plane {
  glm::vec3 n{0, 1, 0};
  float d = 0;  // n . p + d = 0
};

// RANSAC over points of the lower half of the image for a plane whose normal is near camera up
// (the sensor may tilt by up to its motor's 27 degrees, and stand on a table looking down).
std::optional<Plane> floor_plane(const DepthFrame& f, const TrackerOptions& o) {
  std::vector<glm::vec3> pts;
  const int w = f.width(), h = f.height();
  for (int y = h / 2; y < h; y += 2)
    for (int x = 0; x < w; x += 2) {
      std::uint16_t z = f.at(x, y);
      if (z == 0 || z < o.min_depth_m * 1000.0f || z > o.max_depth_m * 1000.0f) continue;
      pts.push_back(depth_to_camera(f.intrinsics, float(x), float(y), float(z)));
    }
  if (pts.size() < 200) return std::nullopt;
  std::mt19937 rng(12345);  // the same answer for the same frame
  std::uniform_int_distribution<std::size_t> pick(0, pts.size() - 1);
  Plane best;
  std::size_t best_in = 0;
  const float tol = 0.03f;
  for (int it = 0; it < 120; ++it) {
    glm::vec3 a = pts[pick(rng)], b = pts[pick(rng)], c = pts[pick(rng)];
    glm::vec3 n = glm::cross(b - a, c - a);
    float len = glm::length(n);
    if (len < 1e-6f) continue;
    n /= len;
    if (n.y < 0) n = -n;
    if (n.y < 0.82f) continue;  // within 35 degrees of up
    Plane p{n, -glm::dot(n, a)};
    std::size_t in = 0, below = 0;
    float lo_x = 1e9f, hi_x = -1e9f;
    for (const auto& q : pts) {
      float dist = glm::dot(p.n, q) + p.d;
      if (std::abs(dist) < tol) ++in, lo_x = std::min(lo_x, q.x), hi_x = std::max(hi_x, q.x);
      else if (dist < -0.1f) ++below;
    }
    // a floor has nothing under it and spreads across the view; a raised thigh or a forearm
    // held level is a small plane with the rest of the body below it
    if (below > pts.size() / 50 || hi_x - lo_x < 0.8f) continue;
    if (in > best_in) best_in = in, best = p;
  }
  // a floor covers a good part of the lower image; a few points on a plane are a body's chance
  if (best_in < pts.size() / 8 || best_in < 150) return std::nullopt;
  return best;
}

struct Region {
  std::vector<std::uint32_t> pixels;
  float median_z = 0, area = 0;
  glm::vec3 lo{1e9f}, hi{-1e9f};
};

}  // namespace

std::optional<DepthFrame> person_segment(const DepthFrame& frame, const TrackerOptions& o, const glm::vec3* last_seen) {
  const int w = frame.width(), h = frame.height();
  const std::size_t n = frame.mm.size();
  const float zmin = o.min_depth_m * 1000.0f, zmax = o.max_depth_m * 1000.0f;
  std::vector<std::uint8_t> usable(n, 0);
  for (std::size_t i = 0; i < n; ++i) usable[i] = frame.mm[i] != 0 && frame.mm[i] >= zmin && frame.mm[i] <= zmax;
  if (auto floor = floor_plane(frame, o)) {
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        std::size_t i = std::size_t(y) * std::size_t(w) + std::size_t(x);
        if (!usable[i]) continue;
        glm::vec3 p = depth_to_camera(frame.intrinsics, float(x), float(y), float(frame.mm[i]));
        if (glm::dot(floor->n, p) + floor->d < 0.04f) usable[i] = 0;  // on or below the floor
      }
  }
  // regions of depth continuity (neighbours within 5 cm + 2% of depth), by an explicit stack
  std::vector<std::int32_t> region(n, -1);
  std::vector<Region> regions;
  std::vector<std::uint32_t> stack;
  for (std::size_t s = 0; s < n; ++s) {
    if (!usable[s] || region[s] >= 0) continue;
    Region r;
    const std::int32_t id = std::int32_t(regions.size());
    stack.assign(1, std::uint32_t(s));
    region[s] = id;
    while (!stack.empty()) {
      std::uint32_t p = stack.back();
      stack.pop_back();
      r.pixels.push_back(p);
      int x = int(p % std::uint32_t(w)), y = int(p / std::uint32_t(w));
      float z = frame.mm[p];
      const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
      for (int k = 0; k < 4; ++k) {
        if (nx[k] < 0 || ny[k] < 0 || nx[k] >= w || ny[k] >= h) continue;
        std::size_t q = std::size_t(ny[k]) * std::size_t(w) + std::size_t(nx[k]);
        if (!usable[q] || region[q] >= 0) continue;
        if (std::abs(float(frame.mm[q]) - z) > 50.0f + 0.02f * z) continue;
        region[q] = id;
        stack.push_back(std::uint32_t(q));
      }
    }
    regions.push_back(std::move(r));
  }
  // measure the regions: size on the image plane, extent in space, median depth
  std::vector<float> zs;
  for (auto& r : regions) {
    if (r.pixels.size() < 30) continue;
    zs.clear();
    for (std::uint32_t p : r.pixels) {
      float z = frame.mm[p];
      zs.push_back(z);
      float pixel_m = z * 0.001f / frame.intrinsics.fx;
      r.area += pixel_m * pixel_m;
      glm::vec3 c = depth_to_camera(frame.intrinsics, float(p % std::uint32_t(w)), float(p / std::uint32_t(w)), z);
      r.lo = glm::min(r.lo, c);
      r.hi = glm::max(r.hi, c);
    }
    std::nth_element(zs.begin(), zs.begin() + std::ptrdiff_t(zs.size() / 2), zs.end());
    r.median_z = zs[zs.size() / 2];
  }
  // A person's size (at least 0.6 m tall and 0.06 m^2), and the least a part of one can be (a
  // crouching child, or half of one cut by a depth jump: 0.35 m and 0.03 m^2).
  const auto person_sized = [](glm::vec3 lo, glm::vec3 hi, float area) { return area >= 0.06f && hi.y - lo.y >= 0.6f; };
  const auto part_sized = [](const Region& r) { return r.area >= 0.03f && r.hi.y - r.lo.y >= 0.35f; };
  // The person grown from region `best`: what else belongs to it (below); nullopt when
  // `whole_person_sized` asks that the whole be a person's size and it is not.
  auto grow = [&](int best, bool whole_person_sized) -> std::optional<DepthFrame> {
    DepthFrame out;
    out.time_s = frame.time_s;
    out.intrinsics = frame.intrinsics;
    out.mm.assign(n, 0);
    const Region& body = regions[std::size_t(best)];
    glm::vec3 whole_lo = body.lo, whole_hi = body.hi;  // the person's extent, joined regions included
    float whole_area = body.area;
    for (std::uint32_t p : body.pixels) out.mm[p] = frame.mm[p];
    // What else belongs to the person: a region
    // - whose middle lies within the body's reach, in front of it or up to 40 cm behind its middle,
    //   and that is no bigger than the body (a hand held out, or legs behind a torso that leans
    //   towards the sensor, that a depth jump cut off; a wall or furniture behind a person is
    //   further than that), or
    // - that touches the body across a gap of lost pixels: within 3 pixels of its edge, at a depth
    //   within 25 cm of the body's there, in 3 places or more (legs cut off at the hips by lost
    //   pixels, whose middle lies half a metre below the upper body and which, seen from the side
    //   in a stride, can hold more pixels than it; furniture a person stands in front of is further
    //   behind than that);
    // and the whole stays a person's size.
    std::vector<int> touches(regions.size(), 0);
    const std::int32_t body_id = std::int32_t(best);
    constexpr int kGap = 3;
    for (std::uint32_t p : body.pixels) {
      const int x = int(p % std::uint32_t(w)), y = int(p / std::uint32_t(w));
      const bool edge = x == 0 || y == 0 || x + 1 == w || y + 1 == h || region[p - 1] != body_id || region[p + 1] != body_id ||
                        region[p - std::uint32_t(w)] != body_id || region[p + std::uint32_t(w)] != body_id;
      if (!edge) continue;
      const float z = frame.mm[p];
      for (int dy = -kGap; dy <= kGap; ++dy)
        for (int dx = -kGap; dx <= kGap; ++dx) {
          const int qx = x + dx, qy = y + dy;
          if (qx < 0 || qy < 0 || qx >= w || qy >= h) continue;
          const std::size_t q = std::size_t(qy) * std::size_t(w) + std::size_t(qx);
          const std::int32_t id = region[q];
          if (id < 0 || id == body_id || std::abs(float(frame.mm[q]) - z) > 250.0f) continue;
          ++touches[std::size_t(id)];
        }
    }
    const glm::vec3 lo = body.lo - glm::vec3(0.3f, 0.3f, 0.9f), hi = body.hi + glm::vec3(0.3f, 0.3f, 0.4f);
    for (std::size_t i = 0; i < regions.size(); ++i) {
      const auto& r = regions[i];
      // regions under 30 pixels were not measured above, and are noise at this size anyway
      if (int(i) == best || r.pixels.size() < 30) continue;
      const glm::vec3 c = 0.5f * (r.lo + r.hi);
      const bool within_reach = c.x >= lo.x && c.y >= lo.y && c.z >= lo.z && c.x <= hi.x && c.y <= hi.y && c.z <= hi.z &&
                                r.pixels.size() <= body.pixels.size() && r.median_z <= body.median_z + 400.0f;
      if (!within_reach && touches[i] < 3) continue;
      const glm::vec3 both_lo = glm::min(body.lo, r.lo), both_hi = glm::max(body.hi, r.hi);
      if (both_hi.y - both_lo.y > 2.6f || both_hi.x - both_lo.x > 2.5f || body.area + r.area > 1.2f) continue;
      for (std::uint32_t p : r.pixels) out.mm[p] = frame.mm[p];
      whole_lo = glm::min(whole_lo, r.lo), whole_hi = glm::max(whole_hi, r.hi), whole_area += r.area;
    }
    if (whole_person_sized && !person_sized(whole_lo, whole_hi, whole_area)) return std::nullopt;
    return out;
  };
  int best = -1;
  for (std::size_t i = 0; i < regions.size(); ++i) {
    const auto& r = regions[i];
    if (r.pixels.size() < 30 || r.hi.y - r.lo.y > 2.6f || r.hi.x - r.lo.x > 2.5f) continue;
    // a person already followed keeps being one when they crouch (a crouching child is under
    // 0.6 m): a region of a part's size around where the last frame had them
    const bool followed = last_seen && part_sized(r) && glm::all(glm::greaterThanEqual(*last_seen, r.lo - glm::vec3(0.3f))) &&
                          glm::all(glm::lessThanEqual(*last_seen, r.hi + glm::vec3(0.3f)));
    if (!person_sized(r.lo, r.hi, r.area) && !followed) continue;
    if (best < 0 || r.median_z < regions[std::size_t(best)].median_z) best = int(i);
  }
  if (best >= 0) return grow(best, false);
  // No region alone is a person's size: a depth jump (at the waist, say) can cut a small person
  // in two, each under 0.6 m. The nearest region of a part's size whose whole, with what joins
  // it, is a person's size.
  std::vector<int> seeds;
  for (std::size_t i = 0; i < regions.size(); ++i) {
    const auto& r = regions[i];
    if (r.pixels.size() >= 30 && part_sized(r) && r.hi.y - r.lo.y <= 2.6f && r.hi.x - r.lo.x <= 2.5f) seeds.push_back(int(i));
  }
  std::sort(seeds.begin(), seeds.end(), [&](int x, int y) { return regions[std::size_t(x)].median_z < regions[std::size_t(y)].median_z; });
  for (int seed : seeds)
    if (auto out = grow(seed, true)) return out;
  return std::nullopt;
}

namespace {

using Mode = PartMode;
constexpr std::size_t kSeeds = 6;

// The skeleton as a tree from the torso: each part's parent and the length of the bone to it, in
// lengths of the torso-neck bone (medians over the embedded library's performers, engine body
// convention: head 0.95, shoulder 0.87, upper arm 1.57, forearm 1.45, torso to hip 1.98, thigh
// 1.96, shank 1.71; people differ from these by a quarter either way).
using J = anim::BodyJoint;
struct Bone {
  J child, parent;
  float ratio;
};
constexpr std::array<Bone, 14> kBones = {{{J::neck, J::torso, 1.0f},
                                          {J::head, J::neck, 0.95f},
                                          {J::left_shoulder, J::neck, 0.87f},
                                          {J::right_shoulder, J::neck, 0.87f},
                                          {J::left_elbow, J::left_shoulder, 1.57f},
                                          {J::right_elbow, J::right_shoulder, 1.57f},
                                          {J::left_hand, J::left_elbow, 1.45f},
                                          {J::right_hand, J::right_elbow, 1.45f},
                                          {J::left_hip, J::torso, 1.98f},
                                          {J::right_hip, J::torso, 1.98f},
                                          {J::left_knee, J::left_hip, 1.96f},
                                          {J::right_knee, J::right_hip, 1.96f},
                                          {J::left_foot, J::left_knee, 1.71f},
                                          {J::right_foot, J::right_knee, 1.71f}}};

}  // namespace

std::array<int, kParts> choose_part_modes(const std::array<std::vector<PartMode>, kParts>& modes,
                                          const std::array<glm::vec3, kParts>& offset) {
  std::array<int, kParts> chosen{};
  auto at = [&](J j, std::size_t k) { return modes[std::size_t(j)][k].p + offset[std::size_t(j)]; };
  if (modes[std::size_t(J::torso)].empty() || modes[std::size_t(J::neck)].empty()) return chosen;
  const float unit = glm::length(at(J::torso, 0) - at(J::neck, 0));
  if (!(unit > 0.08f && unit < 0.6f)) return chosen;
  // cost[j][k]: the best cost of the subtree under part j with j at its mode k; children are
  // visited before parents by walking the bones backwards (each bone's parent comes earlier)
  std::array<std::vector<float>, kParts> cost;
  std::array<std::vector<int>, kBones.size()> pick;  // pick[b][k]: bone b's child mode with its parent at mode k
  for (std::size_t j = 0; j < kParts; ++j) {
    const auto& m = modes[j];
    cost[j].resize(m.size());
    for (std::size_t k = 0; k < m.size(); ++k) cost[j][k] = -std::log(std::max(m[k].density / m[0].density, 1e-6f));
  }
  for (std::size_t b = kBones.size(); b-- > 0;) {
    const auto [child, parent, ratio] = kBones[b];
    const auto& mc = modes[std::size_t(child)];
    const auto& mp = modes[std::size_t(parent)];
    if (mc.empty() || mp.empty()) continue;
    const float expected = ratio * unit;
    pick[b].assign(mp.size(), 0);
    for (std::size_t kp = 0; kp < mp.size(); ++kp) {
      float best = std::numeric_limits<float>::infinity();
      int best_k = 0;
      for (std::size_t kc = 0; kc < mc.size(); ++kc) {
        const float e = (glm::length(at(child, kc) - at(parent, kp)) - expected) / (0.35f * expected);
        const float over = std::max(0.0f, std::abs(e) - 1.0f);
        const float total = cost[std::size_t(child)][kc] + std::log1p(over * over);
        if (total < best) best = total, best_k = int(kc);
      }
      cost[std::size_t(parent)][kp] += best;
      pick[b][kp] = best_k;
    }
  }
  // the torso's best mode, then down the tree
  const auto& ct = cost[std::size_t(J::torso)];
  chosen[std::size_t(J::torso)] = int(std::min_element(ct.begin(), ct.end()) - ct.begin());
  for (std::size_t b = 0; b < kBones.size(); ++b) {
    const auto [child, parent, ratio] = kBones[b];
    const auto& cc = cost[std::size_t(child)];
    if (cc.empty()) continue;
    if (modes[std::size_t(parent)].empty())  // no parent to agree with: the best of its own subtree
      chosen[std::size_t(child)] = int(std::min_element(cc.begin(), cc.end()) - cc.begin());
    else
      chosen[std::size_t(child)] = pick[b][std::size_t(chosen[std::size_t(parent)])];
  }
  return chosen;
}

namespace {
// Mean shift over weighted points (anything with .p and .weight), Gaussian kernel of the given
// bandwidth: seeds are the points in `seed_order` (strongest first), each at least two bandwidths
// from the seeds before it, up to kSeeds (so every blob gets one, not only the strongest); each
// climbs to its mode; seeds that reach the same mode are one. Modes densest first.
template <typename P>
std::vector<PartMode> mean_shift_modes(const std::vector<P>& pts, const std::vector<std::size_t>& seed_order, float bandwidth) {
  const float b2 = bandwidth * bandwidth;
  std::vector<glm::vec3> seeds;
  for (std::size_t k = 0; k < seed_order.size() && seeds.size() < kSeeds; ++k) {
    const glm::vec3 q = pts[seed_order[k]].p;
    bool far = true;
    for (const auto& sd : seeds) far = far && glm::length(q - sd) > 2.0f * bandwidth;
    if (far) seeds.push_back(q);
  }
  std::vector<PartMode> found;
  for (glm::vec3 m : seeds) {
    float density = 0;
    for (int it = 0; it < 12; ++it) {
      glm::vec3 sum(0.0f);
      float wsum = 0;
      for (const auto& q : pts) {
        glm::vec3 d = q.p - m;
        float k = std::exp(-glm::dot(d, d) / b2);
        sum += k * q.weight * q.p;
        wsum += k * q.weight;
      }
      if (wsum <= 0) break;
      glm::vec3 next = sum / wsum;
      density = wsum;
      bool done = glm::length(next - m) < 1e-3f;
      m = next;
      if (done) break;
    }
    if (density <= 0) continue;
    bool merged = false;
    for (auto& f : found)
      if (glm::length(f.p - m) < bandwidth) {
        if (density > f.density) f = {m, density};
        merged = true;
        break;
      }
    if (!merged) found.push_back({m, density});
  }
  std::sort(found.begin(), found.end(), [](const PartMode& x, const PartMode& y) { return x.density > y.density; });
  return found;
}
}  // namespace

PartProposals part_proposals(const PartForest& forest, const DepthFrame& person, const TrackerOptions& o, TrackerView* view) {
  const int w = person.width(), h = person.height(), step = std::max(1, o.pixel_step);
  struct Point {
    glm::vec3 p;
    float area;
    std::array<float, kParts> prob;
  };
  std::vector<Point> pts;
  if (view) {
    view->width = w;
    view->height = h;
    view->parts.assign(person.mm.size(), -1);
  }
  std::array<float, kParts> prob{};
  // (a file may hold votes for some trees and not others: each tree's table is checked below)
  const bool voting = o.offset_votes && std::any_of(forest.trees.begin(), forest.trees.end(), [](const PartTree& t) { return !t.vote_first.empty(); });
  struct Vote {
    glm::vec3 p;
    float weight;
  };
  std::array<std::vector<Vote>, kParts> votes;
  std::vector<std::int32_t> leaves(voting ? forest.trees.size() : 0);
  for (int y = 0; y < h; y += step)
    for (int x = 0; x < w; x += step) {
      std::uint16_t z = person.at(x, y);
      if (z == 0) continue;
      forest_classify(forest, person, x, y, prob, leaves);  // (leaves: empty unless voting)
      float pixel_m = float(z) * 0.001f / person.intrinsics.fx;
      pts.push_back({depth_to_camera(person.intrinsics, float(x), float(y), float(z)), pixel_m * pixel_m * float(step * step), prob});
      if (voting)
        for (std::size_t t = 0; t < leaves.size(); ++t) {
          const auto& tree = forest.trees[t];
          if (leaves[t] < 0 || tree.vote_first.empty()) continue;
          for (std::uint32_t v = tree.vote_first[std::size_t(leaves[t])]; v < tree.vote_first[std::size_t(leaves[t]) + 1]; ++v) {
            const JointVote& jv = tree.votes[v];
            const glm::vec3 off(float(jv.offset_mm[0]) * 0.001f, float(jv.offset_mm[1]) * 0.001f, float(jv.offset_mm[2]) * 0.001f);
            votes[jv.joint].push_back({pts.back().p + off, float(jv.weight) / 255.0f * pts.back().area});
          }
        }
      if (view) {
        auto best = std::max_element(prob.begin(), prob.end());
        auto part = std::int8_t(best - prob.begin());
        for (int dy = 0; dy < step && y + dy < h; ++dy)
          for (int dx = 0; dx < step && x + dx < w; ++dx)
            if (person.at(x + dx, y + dy) != 0) view->parts[std::size_t(y + dy) * std::size_t(w) + std::size_t(x + dx)] = part;
      }
    }
  PartProposals out;
  // a part's candidate pixels: their point, weight (probability times area) and area
  struct Candidate {
    glm::vec3 p;
    float weight, area;
  };
  std::array<std::vector<Mode>, kParts> modes;
  std::array<std::vector<Candidate>, kParts> part_cand;
  for (int c = 0; c < kParts; ++c) {
    auto& cand = part_cand[std::size_t(c)];
    for (const auto& q : pts)
      if (q.prob[std::size_t(c)] > 0.14f) cand.push_back({q.p, q.prob[std::size_t(c)] * q.area, q.area});
    if (cand.empty()) continue;
    // seeds: the strongest points, each at least two bandwidths from the seeds before it (so the
    // seeds cover every blob of the part, not only its strongest), each climbing to its mode
    std::vector<std::size_t> order(cand.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return cand[x].weight > cand[y].weight; });
    modes[std::size_t(c)] = mean_shift_modes(cand, order, o.bandwidth_m);
  }
  if (voting)
    for (int c = 0; c < kParts; ++c) {
      auto& vs = votes[std::size_t(c)];
      if (vs.size() < 20) continue;
      // the mean shift runs over the strongest votes (Girshick et al. keep a sample too), from the
      // strongest ones as seeds, as for the parts' pixels above
      constexpr std::size_t kKeep = 1000;
      if (vs.size() > kKeep) {
        std::nth_element(vs.begin(), vs.begin() + long(kKeep), vs.end(), [](const Vote& a, const Vote& b) { return a.weight > b.weight; });
        vs.resize(kKeep);
      }
      std::sort(vs.begin(), vs.end(), [](const Vote& a, const Vote& b) { return a.weight > b.weight; });
      std::vector<std::size_t> by_weight(vs.size());
      std::iota(by_weight.begin(), by_weight.end(), 0);
      std::vector<Mode> found = mean_shift_modes(vs, by_weight, o.bandwidth_m);
      if (found.empty()) continue;
      // the joint itself, held as a surface mode (the joint offset is added back below)
      for (auto& f : found) f.p -= forest.joint_offset_m[std::size_t(c)];
      modes[std::size_t(c)] = std::move(found);
    }
  const std::array<int, kParts> chosen = o.kinematic ? choose_part_modes(modes, forest.joint_offset_m) : std::array<int, kParts>{};
  for (int c = 0; c < kParts; ++c) {
    const auto& found = modes[std::size_t(c)];
    if (found.empty()) continue;
    const glm::vec3 best_mode = found[std::size_t(chosen[std::size_t(c)])].p;
    float mass = 0, area = 0;
    for (const auto& q : part_cand[std::size_t(c)])
      if (glm::length(q.p - best_mode) < 3.0f * o.bandwidth_m) mass += q.weight, area += q.area;
    out.mode[std::size_t(c)] = best_mode;
    out.mass[std::size_t(c)] = mass;
    out.strength[std::size_t(c)] = area > 0 ? mass / area : 0.0f;
  }
  return out;
}

core::Status tracker_calibrate(PartForest& forest, std::span<const PartImage> images, std::span<const std::array<glm::vec3, kParts>> joints,
                               const TrackerOptions& o) {
  if (images.size() != joints.size() || images.empty())
    return fail(ErrorCode::invalid_argument, "tracker_calibrate: {} images and {} joint sets", images.size(), joints.size());
  // the offset and the typical mass are those of each part's own pixels' mode, whatever votes the
  // forest holds already (a forest calibrated again with --trees-from)
  TrackerOptions surface = o;
  surface.offset_votes = false;
  std::array<std::vector<glm::vec3>, kParts> offset;
  std::array<std::vector<float>, kParts> mass;
  for (std::size_t i = 0; i < images.size(); ++i) {
    PartProposals pp = part_proposals(forest, images[i].depth, surface);
    for (int c = 0; c < kParts; ++c) {
      if (pp.mass[std::size_t(c)] <= 0) continue;
      glm::vec3 truth = image_from_body(joints[i][std::size_t(c)]), mode = pp.mode[std::size_t(c)];
      // only a mode on the joint's own limb says where the joint lies from its surface
      if (glm::length(truth - mode) > 0.25f) continue;
      offset[std::size_t(c)].push_back(truth - mode);
      if (glm::length(truth - mode) < 0.12f) mass[std::size_t(c)].push_back(pp.mass[std::size_t(c)]);
    }
  }
  auto median = [](std::vector<float> v) {
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  for (int c = 0; c < kParts; ++c) {
    const auto& ov = offset[std::size_t(c)];
    if (ov.empty()) continue;
    glm::vec3 m;
    for (int a = 0; a < 3; ++a) {
      std::vector<float> comp;
      for (const auto& v : ov) comp.push_back(v[a]);
      m[a] = std::clamp(median(std::move(comp)), -0.3f, 0.3f);
    }
    forest.joint_offset_m[std::size_t(c)] = m;
    if (!mass[std::size_t(c)].empty()) forest.full_mass[std::size_t(c)] = median(mass[std::size_t(c)]);
  }
  return {};
}

core::Status tracker_calibrate_votes(PartForest& forest, std::span<const PartImage> images,
                                     std::span<const std::array<glm::vec3, kParts>> joints) {
  if (images.size() != joints.size() || images.empty())
    return fail(ErrorCode::invalid_argument, "tracker_calibrate_votes: {} images and {} joint sets", images.size(), joints.size());
  // Which pixels may vote for a joint: those within reach of it (hands, elbows, knees and
  // feet move against the body, so only their own limb's pixels, 12 cm, say where they are; the
  // head, neck, shoulders, torso and hips are found from the trunk around them, 50 cm); then a
  // leaf's vote is the mean of the offsets within kVoteNear (8 cm) of their first mean, weighted
  // by the share of the leaf's pixels that agree, and kept where that share is kVoteShare or more
  // (0.05, 0.12, 0.25 and 0.4 all found 0.80 of the validation joints within 10 cm; 0.4 makes the
  // smallest file, 3.9 MB against 5.8, and the fastest tracker). Chosen on the validation shots
  // (bodytrack eval --validation; docs/BENCHMARKS.md).
  constexpr int kStep = 2;
  constexpr float kVoteNear = 0.08f, kReachTrunk = 0.5f, kReachLimb = 0.12f, kVoteShare = 0.4f;
  auto reach = [](int c) {
    const J j = J(c);
    const bool limb = j == J::left_elbow || j == J::right_elbow || j == J::left_hand || j == J::right_hand || j == J::left_knee ||
                      j == J::right_knee || j == J::left_foot || j == J::right_foot;
    return limb ? kReachLimb : kReachTrunk;
  };
  for (auto& tree : forest.trees) {
    const std::size_t nl = tree.leaves.size();
    std::vector<std::uint32_t> total(nl, 0);
    std::vector<glm::vec4> first(nl * kParts, glm::vec4(0.0f)), second(nl * kParts, glm::vec4(0.0f));
    for (int pass = 0; pass < 2; ++pass)
      for (std::size_t i = 0; i < images.size(); ++i) {
        const DepthFrame& d = images[i].depth;
        std::array<glm::vec3, kParts> truth;
        for (int c = 0; c < kParts; ++c) truth[std::size_t(c)] = image_from_body(joints[i][std::size_t(c)]);
        for (int y = 0; y < d.height(); y += kStep)
          for (int x = 0; x < d.width(); x += kStep) {
            const std::uint16_t z = d.at(x, y);
            if (z == 0) continue;
            const std::int32_t leaf = tree_leaf(tree, d, x, y);
            if (leaf < 0) continue;
            const std::size_t li = std::size_t(leaf);
            const glm::vec3 p = depth_to_camera(d.intrinsics, float(x), float(y), float(z));
            if (pass == 0) ++total[li];
            for (int c = 0; c < kParts; ++c) {
              const glm::vec3 off = truth[std::size_t(c)] - p;
              glm::vec4& acc = pass == 0 ? first[li * kParts + std::size_t(c)] : second[li * kParts + std::size_t(c)];
              if (pass == 0) {
                if (glm::length(off) < reach(c)) acc += glm::vec4(off, 1.0f);
              } else {
                const glm::vec4& f = first[li * kParts + std::size_t(c)];
                if (f.w > 0 && glm::length(off - glm::vec3(f) / f.w) < kVoteNear) acc += glm::vec4(off, 1.0f);
              }
            }
          }
      }
    tree.vote_first.assign(nl + 1, 0);
    tree.votes.clear();
    for (std::size_t li = 0; li < nl; ++li) {
      tree.vote_first[li] = std::uint32_t(tree.votes.size());
      for (int c = 0; c < kParts; ++c) {
        const glm::vec4& a = second[li * kParts + std::size_t(c)];
        if (a.w < 3 || total[li] == 0) continue;
        const float share = a.w / float(total[li]);
        if (share < kVoteShare) continue;
        const glm::vec3 m = glm::vec3(a) / a.w;
        JointVote v;
        v.joint = std::uint8_t(c);
        v.weight = std::uint8_t(std::clamp(std::lround(share * 255.0f), 1l, 255l));
        for (int k = 0; k < 3; ++k) v.offset_mm[std::size_t(k)] = std::int16_t(std::clamp(std::lround(m[k] * 1000.0f), -32000l, 32000l));
        tree.votes.push_back(v);
      }
    }
    tree.vote_first[nl] = std::uint32_t(tree.votes.size());
    if (tree.votes.empty()) tree.vote_first.clear();  // no leaf agrees enough: the tree only classifies
  }
  return {};
}

namespace {
// A frame's depth as the user detection keeps it (BodyTracker::Filter::past).
struct PastDepth {
  double t;
  std::vector<std::uint16_t> mm;
};
}  // namespace

// One Euro filter (Casiez et al. 2012) per joint coordinate: the cutoff rises with speed, so a
// kick is followed with little lag and a still pose is smoothed hard. It also holds what the user
// detection (TrackerOptions::detect_by_motion) keeps between frames.
struct BodyTracker::Filter {
  bool primed = false;
  double last_t = 0;
  std::array<glm::vec3, kParts> x{}, dx{};
  // user detection: the last frames' depth (oldest first), and until when a detected person is
  // still followed without moving
  std::deque<PastDepth> past;
  double detected_until = -1.0;
  bool detected = false;

  static float alpha(float cutoff, float dt) {
    float tau = 1.0f / (2.0f * 3.14159265f * cutoff);
    return 1.0f / (1.0f + tau / dt);
  }
};

BodyTracker::BodyTracker(PartForest forest, TrackerOptions options)
    : forest_(std::move(forest)), options_(options), filter_(std::make_shared<Filter>()) {}

core::Result<BodyTracker> BodyTracker::load(const std::filesystem::path& model, TrackerOptions options) {
  ENGINE_TRY(forest, forest_load(model));
  return BodyTracker(std::move(forest), options);
}

std::filesystem::path BodyTracker::default_model_path() { return core::assets_dir() / "bodytrack" / "body_parts.forest"; }

void BodyTracker::reset() { *filter_ = Filter{}; }

namespace {

DepthFrame halve(const DepthFrame& f) {
  DepthFrame h;
  h.time_s = f.time_s;
  h.intrinsics = f.intrinsics;
  h.intrinsics.width = f.width() / 2;
  h.intrinsics.height = f.height() / 2;
  h.intrinsics.fx *= 0.5f;
  h.intrinsics.fy *= 0.5f;
  // pixel x of the half image is pixel 2x of the full one
  h.intrinsics.cx *= 0.5f;
  h.intrinsics.cy *= 0.5f;
  h.mm.resize(std::size_t(h.width()) * std::size_t(h.height()));
  for (int y = 0; y < h.height(); ++y)
    for (int x = 0; x < h.width(); ++x) h.mm[std::size_t(y) * std::size_t(h.width()) + std::size_t(x)] = f.at(2 * x, 2 * y);
  return h;
}

// User detection: a person found and followed stays one while seen, and this long after the
// last frame with a body (standing still, or lost for a moment).
constexpr double kFollowStill_s = 2.0;

// Whether a region has moved as a person does, against the frame nearest 0.3 s before (at least
// 0.1 s before): at least kMovedShare of its pixels (and 20) lie where that frame saw nothing as
// near. A pixel has moved there when, in that frame, every pixel within one of it was further by
// more than 6 cm plus 2% of the depth (the wall behind a hand that has moved there) or not seen,
// and either one of them was seen or nothing was seen within two pixels (empty space; a sensor's
// holes are small, the space a limb moves into is not). A still object's silhouette flickers by
// a pixel and its holes come and go, neither of which counts (the real recording of a still room
// in ../shared/data: 0.1-0.5% of its largest region); a person waving moves several percent, a
// child's thin arm included, and one stepping in all of theirs.
constexpr float kMovedShare = 0.015f;
bool has_moved(const DepthFrame& region, const std::deque<PastDepth>& past, double now) {
  const PastDepth* ref = nullptr;
  for (const auto& p : past)
    if (now - p.t >= 0.1 && (!ref || std::abs(now - p.t - 0.3) < std::abs(now - ref->t - 0.3))) ref = &p;
  if (!ref) return false;
  const int w = region.width(), h = region.height();
  auto before = [&](int x, int y) -> std::uint16_t {
    return x < 0 || y < 0 || x >= w || y >= h ? 0 : ref->mm[std::size_t(y) * std::size_t(w) + std::size_t(x)];
  };
  std::size_t seen = 0, moved = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::uint16_t z = region.mm[std::size_t(y) * std::size_t(w) + std::size_t(x)];
      if (z == 0) continue;
      ++seen;
      const float near = float(z) + 60.0f + 0.02f * float(z);
      bool away = true, seen_within_one = false;
      for (int dy = -1; dy <= 1 && away; ++dy)
        for (int dx = -1; dx <= 1 && away; ++dx) {
          const std::uint16_t z0 = before(x + dx, y + dy);
          away = z0 == 0 || float(z0) > near;
          seen_within_one = seen_within_one || z0 != 0;
        }
      if (!away) continue;
      bool seen_within_two = seen_within_one;
      for (int dy = -2; dy <= 2 && !seen_within_two; ++dy)
        for (int dx = -2; dx <= 2 && !seen_within_two; ++dx) seen_within_two = before(x + dx, y + dy) != 0;
      moved += seen_within_one || !seen_within_two ? 1 : 0;
    }
  return moved >= 20 && float(moved) >= kMovedShare * float(seen);
}

}  // namespace

core::Result<std::optional<anim::BodyFrame>> BodyTracker::track(const DepthFrame& input) {
  ENGINE_TRY_STATUS(depth_frame_check(input, "depth frame"));
  const DepthFrame halved = input.width() >= 640 ? halve(input) : DepthFrame{};
  const DepthFrame& frame = input.width() >= 640 ? halved : input;
  Filter& f = *filter_;
  if (f.primed && frame.time_s - f.last_t > 0.5) f.primed = false;  // a gap: start again
  // where the person was last seen (image space, as the segmentation measures regions)
  const glm::vec3* last_seen = f.primed ? &f.x[std::size_t(anim::BodyJoint::torso)] : nullptr;
  auto person = person_segment(frame, options_, last_seen);
  if (options_.detect_by_motion) {
    // the frames to compare with: those of this stream before this one (a clock that goes back is
    // another stream or a restart), at most 0.5 s old (has_moved takes the one nearest 0.3 s)
    auto& past = f.past;
    if (!past.empty() && (past.back().t >= frame.time_s || past.back().mm.size() != frame.mm.size())) past.clear();
    while (!past.empty() && frame.time_s - past.front().t > 0.5) past.pop_front();
    if (f.detected && frame.time_s > f.detected_until) f.detected = false;
    if (person && !f.detected) f.detected = has_moved(*person, past, frame.time_s);
    past.push_back({frame.time_s, frame.mm});
    if (past.size() > 20) past.pop_front();
    if (!f.detected) person.reset();  // nobody has moved yet: a still object of a person's size
  }
  if (!person) {
    view_.width = frame.width();
    view_.height = frame.height();
    view_.parts.assign(frame.mm.size(), -1);
    return std::optional<anim::BodyFrame>{};
  }
  PartProposals pp = part_proposals(forest_, *person, options_, &view_);
  anim::BodyFrame b;
  b.time_s = frame.time_s;
  const float dt = f.primed ? float(std::clamp(frame.time_s - f.last_t, 1e-3, 0.5)) : 1.0f / 30.0f;
  // A part's mass is probability times area in m^2, so a child's parts have less of it than the
  // training bodies' typical: the typical masses are scaled by how much mass this body has in all
  // (down to 0.3 of the typical, a body about half the typical height; never up), so that a
  // child's well-seen hand is as trusted as an adult's.
  float size = 1.0f;
  if (options_.size_relative_confidence) {
    float seen = 0, typical = 0;
    for (std::size_t j = 0; j < kParts; ++j) seen += pp.mass[j], typical += forest_.full_mass[j];
    size = typical > 0 ? std::clamp(seen / typical, 0.3f, 1.0f) : 1.0f;
  }
  for (int c = 0; c < kParts; ++c) {
    const std::size_t j = std::size_t(c);
    float full = forest_.full_mass[j] * size;
    // a part seen with at least half the mass of a typical well-found one (for a body this size)
    // is fully trusted (as NiTE reports a tracked joint at 1); less than that, in proportion
    float conf = pp.mass[j] <= 0 ? 0.0f : full > 0 ? std::clamp(2.0f * pp.mass[j] / full, 0.0f, 1.0f) : 0.5f;
    conf *= std::clamp(pp.strength[j] / 0.5f, 0.0f, 1.0f);
    glm::vec3 p = pp.mode[j] + forest_.joint_offset_m[j];
    if (conf <= 0.0f) {
      // nothing of this part is seen: keep the last position if there is one, trusted at 0
      b.positions[j] = f.primed ? f.x[j] : glm::vec3(0.0f);
      b.confidence[j] = 0.0f;
      continue;
    }
    if (f.primed) {
      // agreement over time: a joint that jumps further than a limb can move in one frame
      // (4 m/s) is less trusted
      float jump = glm::length(p - f.x[j]);
      if (jump > 4.0f * dt + 0.05f) conf *= 0.5f;
    }
    if (options_.smooth && f.primed) {
      glm::vec3 dx = (p - f.x[j]) / dt;
      float ad = Filter::alpha(1.0f, dt);
      f.dx[j] = f.dx[j] + ad * (dx - f.dx[j]);
      float cutoff = options_.smooth_min_cutoff_hz + options_.smooth_beta * glm::length(f.dx[j]);
      float a = Filter::alpha(cutoff, dt);
      p = f.x[j] + a * (p - f.x[j]);
    }
    b.positions[j] = p;  // image space until the filter has it (below)
    b.confidence[j] = conf;
  }
  float mean_conf = 0.0f;
  for (float c : b.confidence) mean_conf += c / float(kParts);
  if (mean_conf < options_.min_body_confidence) {
    // not a person after all: no body, and the filter forgets (a person who steps in starts afresh)
    f.primed = false;
    return std::optional<anim::BodyFrame>{};
  }
  for (int c = 0; c < kParts; ++c)
    if (b.confidence[std::size_t(c)] > 0.0f || !f.primed) f.x[std::size_t(c)] = b.positions[std::size_t(c)];
  f.primed = true;
  f.last_t = frame.time_s;
  f.detected_until = frame.time_s + kFollowStill_s;
  for (auto& p : b.positions) p = body_from_image(p);
  return std::optional<anim::BodyFrame>(b);
}

}  // namespace engine::bodytrack
