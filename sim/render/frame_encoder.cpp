#include "sim/render/frame_encoder.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "sim/render/footprint_raster.h"

namespace clasp::sim::render {
namespace {

using cplx = std::complex<double>;
constexpr double kPi = std::numbers::pi;

// HSV thresholds (OpenCV: H in [0, 180), S and V in [0, 255]). Top faces have the block colour
// exactly (S = 153, V = 255); side faces are at most kSideShadeMax (V <= 158), the board and
// table are grey or near-black, so V >= 200 keeps only tops.
constexpr int kMinSat = 100, kMinTopValue = 200;
struct HueRange {
  int lo, hi;
};
constexpr std::array<HueRange, 4> kHue{{{170, 10}, {110, 130}, {50, 70}, {20, 40}}};  // Color order
// Effector top: grey (S ~ 0), V ~ 199.
constexpr int kEffMaxSat = 40, kEffMinValue = 170, kEffMaxValue = 230;
constexpr uint8_t kEffectorClass = 5;

// The HSV rules above for one colour (OpenCV HSV of an 8-bit BGR pixel).
uint8_t classify_hsv(int h, int s, int v) {
  if (s >= kMinSat && v >= kMinTopValue) {
    for (int c = 0; c < 4; ++c) {
      const HueRange r = kHue[c];
      const bool in = r.lo <= r.hi ? (h >= r.lo && h <= r.hi) : (h >= r.lo || h <= r.hi);
      if (in) return static_cast<uint8_t>(1 + c);
    }
    return 0;
  }
  if (s <= kEffMaxSat && v >= kEffMinValue && v <= kEffMaxValue) return kEffectorClass;
  return 0;
}

// A connected region of one colour: its pixels' indices and metric stats on the top plane.
struct Blob {
  std::vector<int> pixels;
  // The blob's bounding box grown by kRoiPad pixels, and which of its pixels are the blob's:
  // the window where fitted footprints are compared with what was seen.
  std::vector<int> roi;
  std::vector<uint8_t> inside;
  std::vector<double> rx, ry, ra;  // roi pixels' plane points and areas, contiguous for fitting
  double area = 0;  // m^2
  Vec2 centroid;
  bool touches_border = false;
};

constexpr int kRoiPad = 3;
// Splitting stops trying starts once a coarse fit mismatches less than this fraction of the blob.
constexpr double kGoodFit = 0.04;

struct Pose {
  double x = 0, y = 0, yaw = 0;
};

double wrap_angle(double a, double period) {
  a = std::fmod(a, period);
  return a < 0 ? a + period : a;
}

}  // namespace

struct FrameEncoder::Impl {
  int W = 0, H = 0;
  // Per pixel: the centre's point on the plane z = kBlockHeight (metres) and the pixel's area
  // there (m^2). Rows of W, H rows.
  std::vector<double> px, py, pa;
  // Local metric size of a pixel (metres per pixel along u and v), for erosion kernels.
  std::vector<float> du, dv;
  cv::Mat labels, mask, fill, roi;
  // Pixel class by colour, indexed by BGR quantised to 5 bits per channel: 0 = nothing,
  // 1 + Color for a block top, kEffectorClass for the effector's top. Built from the HSV rules.
  std::vector<uint8_t> lut;
  std::vector<std::vector<cv::Point>> contours;
  std::vector<Blob> blobs;
  std::array<std::vector<uint8_t>, 2> hit_cache;  // scratch for refine()
  std::vector<uint8_t> hit_trial;

  void blobs_of(const cv::Mat& m, double min_area) {
    blobs.clear();
    contours.clear();
    cv::findContours(m, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    for (size_t c = 0; c < contours.size(); ++c) {
      const cv::Rect r = cv::boundingRect(contours[c]);
      if (r.area() < 4) continue;
      cv::drawContours(fill, contours, static_cast<int>(c), cv::Scalar(255), cv::FILLED, cv::LINE_8);
      Blob b;
      double sx = 0, sy = 0;
      const int j0 = std::max(0, r.y - kRoiPad), j1 = std::min(H, r.y + r.height + kRoiPad);
      const int i0 = std::max(0, r.x - kRoiPad), i1 = std::min(W, r.x + r.width + kRoiPad);
      for (int j = j0; j < j1; ++j) {
        const uint8_t* f = fill.ptr<uint8_t>(j);
        const uint8_t* mm = m.ptr<uint8_t>(j);
        for (int i = i0; i < i1; ++i) {
          const int k = j * W + i;
          const bool in = f[i] && mm[i];
          b.roi.push_back(k);
          b.inside.push_back(in);
          b.rx.push_back(px[k]);
          b.ry.push_back(py[k]);
          b.ra.push_back(pa[k]);
          if (!in) continue;
          b.pixels.push_back(k);
          b.area += pa[k];
          sx += pa[k] * px[k];
          sy += pa[k] * py[k];
        }
      }
      fill(r).setTo(0);
      if (b.area < min_area) continue;
      b.centroid = {sx / b.area, sy / b.area};
      b.touches_border = r.x == 0 || r.y == 0 || r.x + r.width == W || r.y + r.height == H;
      blobs.push_back(std::move(b));
    }
    std::sort(blobs.begin(), blobs.end(), [](const Blob& a, const Blob& b) { return a.area > b.area; });
  }

  // Pose of `shape` from the moments of a pixel set (indices), metres/radians.
  Pose pose_from_moments(const std::vector<int>& pix, Shape shape) const {
    const FootprintRaster& t = footprint_raster(shape);
    double s = 0, sx = 0, sy = 0;
    for (int k : pix) {
      s += pa[k];
      sx += pa[k] * px[k];
      sy += pa[k] * py[k];
    }
    Pose p;
    if (s <= 0) return p;
    const cplx z0(sx / s, sy / s);
    std::array<cplx, 6> c{};
    for (int k : pix) {
      const cplx z = cplx(px[k], py[k]) - z0;
      cplx zn = z * z;
      for (int n = 2; n < 6; ++n, zn *= z) c[n] += zn * pa[k];
    }
    const int order = symmetry_order(shape);
    double yaw = 0;
    if (order > 1) {
      const cplx e = c[order] * std::conj(t.moment(order));
      yaw = std::arg(e) / order;
    } else {
      // Order 2 gives the axis (mod pi); order 3 says which way the crescent opens.
      const double base = std::arg(c[2] * std::conj(t.moment(2))) / 2;
      double best = -1e300;
      for (double cand : {base, base + kPi}) {
        const double score = std::real(c[3] * std::conj(std::polar(1.0, 3 * cand) * t.moment(3)));
        if (score > best) {
          best = score;
          yaw = cand;
        }
      }
    }
    // The body origin sits at -R(yaw) * template centroid from the shape's centroid.
    const double cy = std::cos(yaw), sy2 = std::sin(yaw);
    const Vec2 g = t.centroid();
    p.x = z0.real() - (cy * g.x - sy2 * g.y);
    p.y = z0.imag() - (sy2 * g.x + cy * g.y);
    p.yaw = yaw;
    return p;
  }

  // Mismatch (m^2) between a blob and the union of posed footprints over the blob's window:
  // pixels seen but not predicted, predicted but not seen, and predicted twice (overlap). The
  // renderer colours a pixel when its centre lies in a top face, and this tests pixel centres
  // against the same footprints, so the true poses score ~0.
  double cost(const Blob& blob, const Shape* shapes, const Pose* poses, int n) const {
    double bad = 0;
    std::array<double, 2> c{}, s{};
    for (int q = 0; q < n; ++q) {
      c[q] = std::cos(poses[q].yaw);
      s[q] = std::sin(poses[q].yaw);
    }
    for (size_t t = 0; t < blob.roi.size(); ++t) {
      const int k = blob.roi[t];
      int hits = 0;
      for (int q = 0; q < n; ++q)
        hits += footprint_raster(shapes[q]).contains_posed(px[k], py[k], poses[q].x, poses[q].y, c[q], s[q]);
      if ((hits > 0) != (blob.inside[t] != 0) || hits > 1) bad += pa[k];
    }
    return bad;
  }

  // Body origin from the footprint's centroid position and yaw, and back. Searching over the
  // centroid decouples rotation from translation (the moon's origin is ~8 mm off its centroid).
  static Pose origin_from_centroid(Shape shape, const Pose& c) {
    const Vec2 g = footprint_raster(shape).centroid();
    const double cs = std::cos(c.yaw), sn = std::sin(c.yaw);
    return {c.x - (cs * g.x - sn * g.y), c.y - (sn * g.x + cs * g.y), c.yaw};
  }
  static Pose centroid_from_origin(Shape shape, const Pose& o) {
    const Vec2 g = footprint_raster(shape).centroid();
    const double cs = std::cos(o.yaw), sn = std::sin(o.yaw);
    return {o.x + (cs * g.x - sn * g.y), o.y + (sn * g.x + cs * g.y), o.yaw};
  }

  // Which window pixels' centres fall inside one posed footprint (1/0 per blob.roi entry).
  void hits_of(const Blob& blob, Shape shape, const Pose& pose, std::vector<uint8_t>& out) const {
    const FootprintRaster& t = footprint_raster(shape);
    const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
    const size_t n = blob.roi.size();
    out.resize(n);
    const double* x = blob.rx.data();
    const double* y = blob.ry.data();
    for (size_t i = 0; i < n; ++i) out[i] = t.contains_posed(x[i], y[i], pose.x, pose.y, c, s);
  }

  // cost() for shapes whose per-pixel hits are already known.
  double cost_of_hits(const Blob& blob, const std::vector<uint8_t>* hits, int n) const {
    double bad = 0;
    for (size_t i = 0; i < blob.roi.size(); ++i) {
      const int h = n == 1 ? hits[0][i] : hits[0][i] + hits[1][i];
      if ((h > 0) != (blob.inside[i] != 0) || h > 1) bad += blob.ra[i];
    }
    return bad;
  }

  // Coordinate descent on the poses (centroid x, y and yaw per shape) to minimise cost(), from
  // steps pos_step (m) and yaw_step (rad), halving them until pos_step < min_pos_step. The other
  // shape's pixel hits are cached while one shape moves.
  double refine(const Blob& blob, const Shape* shapes, Pose* poses, int n, double pos_step,
                double yaw_step, double min_pos_step = 0.0002) {
    Pose cen[2];
    for (int q = 0; q < n; ++q) {
      cen[q] = centroid_from_origin(shapes[q], poses[q]);
      hits_of(blob, shapes[q], poses[q], hit_cache[q]);
    }
    double best = cost_of_hits(blob, hit_cache.data(), n);
    while (pos_step >= min_pos_step) {
      bool improved = false;
      for (int q = 0; q < n; ++q)
        for (int d = 0; d < 3; ++d)
          for (double sign : {1.0, -1.0}) {
            Pose c = cen[q];
            double& v = d == 0 ? c.x : d == 1 ? c.y : c.yaw;
            v += sign * (d == 2 ? yaw_step : pos_step);
            hits_of(blob, shapes[q], origin_from_centroid(shapes[q], c), hit_trial);
            std::swap(hit_cache[q], hit_trial);
            const double e = cost_of_hits(blob, hit_cache.data(), n);
            if (e < best) {
              best = e;
              cen[q] = c;
              improved = true;
            } else {
              std::swap(hit_cache[q], hit_trial);  // keep the current pose's hits
            }
          }
      if (!improved) {
        pos_step *= 0.5;
        yaw_step *= 0.5;
      }
    }
    for (int q = 0; q < n; ++q) poses[q] = origin_from_centroid(shapes[q], cen[q]);
    return best;
  }

  // The metric centroid of a pixel set.
  Vec2 centroid_of(const std::vector<int>& pix) const {
    double s = 0, sx = 0, sy = 0;
    for (int k : pix) {
      s += pa[k];
      sx += pa[k] * px[k];
      sy += pa[k] * py[k];
    }
    return {sx / s, sy / s};
  }

  // What survives eroding the blob's mask by a metric disc (~14 mm, smaller if nothing does),
  // drawn as an ellipse in pixels: its largest component's pixels, or none.
  std::vector<int> eroded_core(const Blob& blob) {
    cv::Rect r;
    {
      int i0 = W, i1 = 0, j0 = H, j1 = 0;
      for (int k : blob.pixels) {
        i0 = std::min(i0, k % W), i1 = std::max(i1, k % W);
        j0 = std::min(j0, k / W), j1 = std::max(j1, k / W);
      }
      r = cv::Rect(i0, j0, i1 - i0 + 1, j1 - j0 + 1);
    }
    const int pad = 2;
    roi.create(r.height + 2 * pad, r.width + 2 * pad, CV_8U);
    roi.setTo(0);
    for (int k : blob.pixels) roi.at<uint8_t>(k / W - r.y + pad, k % W - r.x + pad) = 255;
    const int ck = blob.pixels[blob.pixels.size() / 2];
    std::vector<int> core;
    for (double radius : {0.014, 0.012, 0.010, 0.007}) {
      const int rx = std::max(1, static_cast<int>(std::lround(radius / du[ck])));
      const int ry = std::max(1, static_cast<int>(std::lround(radius / dv[ck])));
      cv::Mat eroded;
      cv::erode(roi, eroded, cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * rx + 1, 2 * ry + 1}));
      cv::Mat labels, stats, cents;
      const int nl = cv::connectedComponentsWithStats(eroded, labels, stats, cents, 8, CV_32S);
      if (nl <= 1) continue;
      int best = 1;
      for (int l = 2; l < nl; ++l)
        if (stats.at<int>(l, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA)) best = l;
      for (int j = 0; j < labels.rows; ++j)
        for (int i = 0; i < labels.cols; ++i)
          if (labels.at<int>(j, i) == best) core.push_back((j + r.y - pad) * W + (i + r.x - pad));
      break;
    }
    return core;
  }

  struct YawCandidate {
    double yaw, covered;
  };

  // The convex block's yaw scanned at the seed (its centroid): 24 yaws over its period, best
  // coverage of the blob's pixels first.
  std::vector<YawCandidate> scan_yaw(const Blob& blob, Shape convex, Vec2 seed) const {
    const FootprintRaster& tc = footprint_raster(convex);
    const double period = 2 * kPi / symmetry_order(convex);
    std::vector<YawCandidate> cands;
    for (int a = 0; a < 24; ++a) {
      const double yaw = period * a / 24;
      const double c = std::cos(yaw), s = std::sin(yaw);
      const Vec2 g = tc.centroid();
      const double ox = seed.x - (c * g.x - s * g.y), oy = seed.y - (s * g.x + c * g.y);
      double cov = 0;
      for (int k : blob.pixels)
        if (tc.contains_posed(px[k], py[k], ox, oy, c, s)) cov += pa[k];
      cands.push_back({yaw, cov});
    }
    std::sort(cands.begin(), cands.end(),
              [](const YawCandidate& a, const YawCandidate& b) { return a.covered > b.covered; });
    return cands;
  }

  // A concave block hugging the convex one can sit in a local minimum turned by 10-25 deg:
  // tries turning it about its centroid and keeps any start that descends lower.
  void turn_concave(const Blob& blob, const Shape* shapes, double good, double& best_cost, Pose& pc, Pose& pk) {
    const Shape concave = shapes[1];
    const Pose base = pk;
    for (double turn : {-0.4, -0.2, 0.2, 0.4}) {
      if (best_cost <= good) break;
      Pose c = centroid_from_origin(concave, base);
      c.yaw += turn;
      Pose q[2] = {pc, origin_from_centroid(concave, c)};
      const double cst = refine(blob, shapes, q, 2, 0.002, 4 * kPi / 180, 0.001);
      if (cst < best_cost) {
        best_cost = cst;
        pc = q[0];
        pk = q[1];
      }
    }
  }

  // Splits one blob holding both blocks of a colour: `convex` (cube/pentagon) and `concave`
  // (moon/star). The convex block survives an erosion that removes the thin concave one, which
  // seeds its position; its yaw is scanned; the rest of the blob seeds the other; then both are
  // refined together. Kept out of line: inlined into its caller, GCC fuses its products into
  // FMAs differently and the split poses move in the last bits.
  __attribute__((noinline)) void split(const Blob& blob, Shape convex, Shape concave, Pose& pc, Pose& pk) {
    const std::vector<int> core = eroded_core(blob);
    const Vec2 seed = core.empty() ? blob.centroid : centroid_of(core);
    const FootprintRaster& tc = footprint_raster(convex);
    const std::vector<YawCandidate> cands = scan_yaw(blob, convex, seed);
    const Shape shapes[2] = {convex, concave};
    double best_cost = 1e300;
    std::vector<int> rest;
    // A coarse fit within kGoodFit of the blob's area is the right basin: stop searching.
    const double good = kGoodFit * blob.area;
    for (int t = 0; t < 3 && best_cost > good; ++t) {
      const double yaw = cands[t].yaw;
      const double c = std::cos(yaw), s = std::sin(yaw);
      const Vec2 g = tc.centroid();
      Pose p[2];
      p[0] = {seed.x - (c * g.x - s * g.y), seed.y - (s * g.x + c * g.y), yaw};
      rest.clear();
      for (int k : blob.pixels)
        if (!tc.contains_posed(px[k], py[k], p[0].x, p[0].y, c, s)) rest.push_back(k);
      p[1] = pose_from_moments(rest.empty() ? blob.pixels : rest, concave);
      // The remainder still holds slivers of the convex block, which can flip the moon's
      // direction or turn the star by up to half its period: refine from both readings.
      const double flip = concave == Shape::kMoon ? kPi : kPi / 5;
      for (int f = 0; f < 2 && best_cost > good; ++f) {
        Pose q[2] = {p[0], p[1]};
        if (f == 1) {
          // Rotate about the concave block's centroid, not its origin.
          const FootprintRaster& tk = footprint_raster(concave);
          const Vec2 g = tk.centroid();
          const double c0 = std::cos(p[1].yaw), s0 = std::sin(p[1].yaw);
          const Vec2 cen{p[1].x + c0 * g.x - s0 * g.y, p[1].y + s0 * g.x + c0 * g.y};
          q[1].yaw = p[1].yaw + flip;
          const double c1 = std::cos(q[1].yaw), s1 = std::sin(q[1].yaw);
          q[1].x = cen.x - (c1 * g.x - s1 * g.y);
          q[1].y = cen.y - (s1 * g.x + c1 * g.y);
        }
        // Coarse descent for every start; only the best one is polished below.
        const double cst = refine(blob, shapes, q, 2, 0.002, 4 * kPi / 180, 0.001);
        if (cst < best_cost) {
          best_cost = cst;
          pc = q[0];
          pk = q[1];
        }
      }
    }
    turn_concave(blob, shapes, good, best_cost, pc, pk);
    Pose fin[2] = {pc, pk};
    refine(blob, shapes, fin, 2, 0.0005, 1 * kPi / 180);
    pc = fin[0];
    pk = fin[1];
  }
  // One pass classifies every pixel through the LUT into `labels` (cheaper than HSV + six
  // inRange calls).
  void classify(const cv::Mat& bgr) {
    for (int j = 0; j < H; ++j) {
      const uint8_t* src = bgr.ptr<uint8_t>(j);
      uint8_t* dst = labels.ptr<uint8_t>(j);
      for (int i = 0; i < W; ++i, src += 3)
        dst[i] = lut[((src[0] >> 3) << 10) | ((src[1] >> 3) << 5) | (src[2] >> 3)];
    }
  }

  static void set_block(FrameEstimate& out, int i, const Pose& p, bool from_split) {
    BlockEstimate& b = out.blocks[i];
    b.position = {p.x, p.y};
    b.yaw = wrap_angle(p.yaw, 2 * kPi / symmetry_order(kBlocks[i].shape));
    b.visible = on_board(b.position);
    b.split = from_split;
  }

  // The two blocks of colour `col`: one convex (cube/pentagon, block ia), one concave
  // (moon/star, block ib).
  void estimate_colour(int col, FrameEstimate& out) {
    cv::compare(labels, cv::Scalar(1 + col), mask, cv::CMP_EQ);
    int ia = -1, ib = -1;
    for (int i = 0; i < kNumBlocks; ++i) {
      if (static_cast<int>(kBlocks[i].color) != col) continue;
      const Shape s = kBlocks[i].shape;
      ((s == Shape::kCube || s == Shape::kPentagon) ? ia : ib) = i;
    }
    CLASP_ASSERT(ia >= 0 && ib >= 0, "BLOCK_8 has one convex and one concave block per colour");
    const Shape sa = kBlocks[ia].shape, sb = kBlocks[ib].shape;
    const double area_a = footprint_raster(sa).area(), area_b = footprint_raster(sb).area();
    blobs_of(mask, 0.25 * std::min(area_a, area_b));
    if (blobs.size() > 2) blobs.resize(2);
    if (blobs.size() == 1 && blobs[0].area > 1.3 * std::max(area_a, area_b)) {
      Pose pose_a, pose_b;
      split(blobs[0], sa, sb, pose_a, pose_b);
      set_block(out, ia, pose_a, true);
      set_block(out, ib, pose_b, true);
      return;
    }
    assign_blobs(ia, ib, out);
  }

  // Each blob is one block: picks the assignment whose fitted footprints explain the pixels best.
  void assign_blobs(int ia, int ib, FrameEstimate& out) {
    const Shape sa = kBlocks[ia].shape, sb = kBlocks[ib].shape;
    std::vector<std::array<Pose, 2>> fits;  // per blob: as shape a, as shape b
    std::vector<std::array<double, 2>> costs;
    for (const Blob& b : blobs) {
      std::array<Pose, 2> f{pose_from_moments(b.pixels, sa), pose_from_moments(b.pixels, sb)};
      std::array<double, 2> c{cost(b, &sa, &f[0], 1), cost(b, &sb, &f[1], 1)};
      fits.push_back(f);
      costs.push_back(c);
    }
    if (blobs.size() == 1) {
      if (costs[0][0] <= costs[0][1]) set_block(out, ia, fits[0][0], false); else set_block(out, ib, fits[0][1], false);
    } else if (blobs.size() == 2) {
      // A blob cut by the image border fits neither shape well: let the whole one decide.
      bool straight;
      if (blobs[0].touches_border != blobs[1].touches_border) {
        const int w = blobs[0].touches_border ? 1 : 0;
        straight = (costs[w][0] <= costs[w][1]) == (w == 0);
      } else {
        straight = costs[0][0] + costs[1][1] <= costs[0][1] + costs[1][0];
      }
      if (straight) {
        set_block(out, ia, fits[0][0], false);
        set_block(out, ib, fits[1][1], false);
      } else {
        set_block(out, ia, fits[1][0], false);
        set_block(out, ib, fits[0][1], false);
      }
    }
  }

  // The effector's grey top disc; the workspace centre when it is not seen.
  void estimate_effector(FrameEstimate& out) {
    cv::compare(labels, cv::Scalar(kEffectorClass), mask, cv::CMP_EQ);
    const double disc = kPi * kEffectorRadius * kEffectorRadius;
    blobs_of(mask, 0.3 * disc);
    out.effector = {0.5 * (kWorkspaceXMin + kWorkspaceXMax), 0.5 * (kWorkspaceYMin + kWorkspaceYMax)};
    if (!blobs.empty() && blobs[0].area < 2.0 * disc) {
      out.effector_found = true;
      out.effector = blobs[0].centroid;
    }
  }
};

FrameEncoder::FrameEncoder(RenderConfig config)
    : config_(config), camera_(config.width, config.height), impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.W = config.width;
  m.H = config.height;
  const size_t n = static_cast<size_t>(m.W) * m.H;
  m.px.resize(n);
  m.py.resize(n);
  m.pa.resize(n);
  m.du.resize(n);
  m.dv.resize(n);
  const double h = kBlockHeight;
  for (int j = 0; j < m.H; ++j)
    for (int i = 0; i < m.W; ++i) {
      const size_t k = static_cast<size_t>(j) * m.W + i;
      const Vec2 c = camera_.unproject(i + 0.5, j + 0.5, h);
      const Vec2 p00 = camera_.unproject(i, j, h), p10 = camera_.unproject(i + 1, j, h),
                 p11 = camera_.unproject(i + 1, j + 1, h), p01 = camera_.unproject(i, j + 1, h);
      m.px[k] = c.x;
      m.py[k] = c.y;
      // Shoelace area of the pixel's footprint on the plane (a convex quad).
      m.pa[k] = 0.5 * std::abs((p00.x * p10.y - p10.x * p00.y) + (p10.x * p11.y - p11.x * p10.y) +
                               (p11.x * p01.y - p01.x * p11.y) + (p01.x * p00.y - p00.x * p01.y));
      m.du[k] = static_cast<float>(std::hypot(p10.x - p00.x, p10.y - p00.y));
      m.dv[k] = static_cast<float>(std::hypot(p01.x - p00.x, p01.y - p00.y));
    }
  m.fill = cv::Mat::zeros(m.H, m.W, CV_8U);
  m.labels.create(m.H, m.W, CV_8U);
  // The LUT: each 5-bit cell is classified by its centre colour.
  cv::Mat cells(1, 32768, CV_8UC3), cells_hsv;
  for (int k = 0; k < 32768; ++k)
    cells.at<cv::Vec3b>(0, k) = {static_cast<uint8_t>(((k >> 10) & 31) * 8 + 4),
                                 static_cast<uint8_t>(((k >> 5) & 31) * 8 + 4),
                                 static_cast<uint8_t>((k & 31) * 8 + 4)};
  cv::cvtColor(cells, cells_hsv, cv::COLOR_BGR2HSV);
  m.lut.resize(32768);
  for (int k = 0; k < 32768; ++k) {
    const cv::Vec3b hsv = cells_hsv.at<cv::Vec3b>(0, k);
    m.lut[k] = classify_hsv(hsv[0], hsv[1], hsv[2]);
  }
}

FrameEncoder::~FrameEncoder() = default;

FrameEstimate FrameEncoder::estimate(const cv::Mat& bgr) {
  CLASP_CHECK(!bgr.empty(), "FrameEncoder: empty frame");
  CLASP_CHECK(bgr.type() == CV_8UC3, "FrameEncoder: frame must be CV_8UC3 (BGR), got type ", bgr.type());
  CLASP_CHECK(bgr.cols == config_.width && bgr.rows == config_.height, "FrameEncoder: frame is ",
              bgr.cols, "x", bgr.rows, ", encoder expects ", config_.width, "x", config_.height);
  Impl& m = *impl_;
  FrameEstimate out;
  m.classify(bgr);
  for (int col = 0; col < 4; ++col) m.estimate_colour(col, out);
  m.estimate_effector(out);
  return out;
}

void FrameEncoder::to_state_vector(const FrameEstimate& e, std::span<float> out) {
  CLASP_CHECK(out.size() == static_cast<size_t>(kStateDim), "FrameEncoder: output needs ", kStateDim,
              " floats, got ", out.size());
  std::array<BlockPose, kNumBlocks> poses{};
  std::array<bool, kNumBlocks> visible{};
  for (int i = 0; i < kNumBlocks; ++i) {
    poses[i] = {e.blocks[i].position, e.blocks[i].yaw};
    visible[i] = e.blocks[i].visible;
  }
  state_vector(poses, visible, e.effector, out);
}

void FrameEncoder::encode(const cv::Mat& bgr, std::span<float> out) {
  CLASP_CHECK(out.size() == static_cast<size_t>(kStateDim), "FrameEncoder: output needs ", kStateDim,
              " floats, got ", out.size());
  to_state_vector(estimate(bgr), out);
}

}  // namespace clasp::sim::render
