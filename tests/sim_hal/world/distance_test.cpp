// SPDX-License-Identifier: MIT
// Primitive distances against closed forms and brute-force references written independently here.
#include "sim_hal/world/distance.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>

namespace strider::sim {
namespace {

using core::Transform;
using core::Vec3;

Transform RandomPose(std::mt19937_64* rng, double spread) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Quaterniond q(u(*rng), u(*rng), u(*rng), u(*rng));
  if (q.norm() < 1e-3) q = Eigen::Quaterniond::Identity();
  q.normalize();
  Transform X;
  X.R = q.toRotationMatrix();
  X.p = spread * Vec3(u(*rng), u(*rng), u(*rng));
  return X;
}

// Closest point of segment [p0, p1] to segment [q0, q1]: distance by a fine 1-D search refined with the exact
// point-segment distance (independent of the library's code).
double PointSegment(const Vec3& x, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double t = std::clamp((x - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + t * ab - x).norm();
}

double SegmentSegment(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1) {
  // The distance from a point moving along one segment to the other segment is convex in the parameter:
  // golden-section search is exact to the tolerance.
  auto f = [&](double s) { return PointSegment(p0 + s * (p1 - p0), q0, q1); };
  double lo = 0.0, hi = 1.0;
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int i = 0; i < 200; ++i) {
    const double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
    if (f(a) < f(b))
      hi = b;
    else
      lo = a;
  }
  return std::min({f(0.5 * (lo + hi)), f(0.0), f(1.0)});
}

std::array<Vec3, 8> Corners(const Primitive& box) {
  std::array<Vec3, 8> c;
  for (int i = 0; i < 8; ++i)
    c[static_cast<std::size_t>(i)] =
        box.X_WG * Vec3((i & 1 ? 1 : -1) * box.half_extents.x(), (i & 2 ? 1 : -1) * box.half_extents.y(),
                        (i & 4 ? 1 : -1) * box.half_extents.z());
  return c;
}

double PointBox(const Vec3& x, const Primitive& box) {
  const Vec3 p = box.X_WG.R.transpose() * (x - box.X_WG.p);
  return (p.cwiseAbs() - box.half_extents).cwiseMax(0.0).norm();
}

// Exact distance of two separated boxes: min over vertex-box and edge-edge pairs (the closest features of two
// disjoint convex polytopes are a vertex and a face, or two edges).
double BoxBoxReference(const Primitive& a, const Primitive& b) {
  const auto ca = Corners(a), cb = Corners(b);
  double d = INFINITY;
  for (const auto& v : ca) d = std::min(d, PointBox(v, b));
  for (const auto& v : cb) d = std::min(d, PointBox(v, a));
  auto edges = [](const std::array<Vec3, 8>& c) {
    std::array<std::pair<Vec3, Vec3>, 12> e;
    int n = 0;
    for (int i = 0; i < 8; ++i)
      for (int bit = 1; bit < 8; bit <<= 1)
        if (!(i & bit))
          e[static_cast<std::size_t>(n++)] = {c[static_cast<std::size_t>(i)], c[static_cast<std::size_t>(i | bit)]};
    return e;
  };
  for (const auto& ea : edges(ca))
    for (const auto& eb : edges(cb)) d = std::min(d, SegmentSegment(ea.first, ea.second, eb.first, eb.second));
  return d;
}

// Separating-axis test for two boxes (15 axes: 3 + 3 face normals, 9 edge cross products).
bool Separated(const Primitive& a, const Primitive& b) {
  std::array<Vec3, 15> axes;
  int n = 0;
  for (int i = 0; i < 3; ++i) axes[static_cast<std::size_t>(n++)] = a.X_WG.R.col(i);
  for (int i = 0; i < 3; ++i) axes[static_cast<std::size_t>(n++)] = b.X_WG.R.col(i);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) axes[static_cast<std::size_t>(n++)] = a.X_WG.R.col(i).cross(b.X_WG.R.col(j));
  const auto ca = Corners(a), cb = Corners(b);
  for (const auto& ax : axes) {
    if (ax.norm() < 1e-9) continue;
    double amin = INFINITY, amax = -INFINITY, bmin = INFINITY, bmax = -INFINITY;
    for (const auto& c : ca) {
      amin = std::min(amin, ax.dot(c));
      amax = std::max(amax, ax.dot(c));
    }
    for (const auto& c : cb) {
      bmin = std::min(bmin, ax.dot(c));
      bmax = std::max(bmax, ax.dot(c));
    }
    if (amax < bmin || bmax < amin) return true;
  }
  return false;
}

// Upper bound on the distance of a cylinder to another shape by dense sampling of the cylinder's surface.
template <typename DistToOther>
double SampledCylinder(const Primitive& cyl, DistToOther dist) {
  double d = INFINITY;
  constexpr int kAround = 720, kAlong = 60, kRadial = 30;
  for (int i = 0; i < kAround; ++i) {
    const double th = 2.0 * M_PI * i / kAround;
    for (int k = 0; k <= kAlong; ++k) {
      const double z = -cyl.half_length + 2.0 * cyl.half_length * k / kAlong;
      d = std::min(d, dist(cyl.X_WG * Vec3(cyl.radius * std::cos(th), cyl.radius * std::sin(th), z)));
    }
    for (int r = 0; r < kRadial; ++r)
      for (const double z : {-cyl.half_length, cyl.half_length}) {
        const double rr = cyl.radius * r / kRadial;
        d = std::min(d, dist(cyl.X_WG * Vec3(rr * std::cos(th), rr * std::sin(th), z)));
      }
  }
  return d;
}

TEST(DistanceTest, SpherePairIsCentreDistanceMinusRadii) {
  const auto a = Primitive::Sphere(Vec3(0, 0, 0), 0.3);
  const auto b = Primitive::Sphere(Vec3(1, 2, 2), 0.5);
  EXPECT_NEAR(Distance(a, b), 3.0 - 0.8, 1e-15);
  EXPECT_NEAR(GjkDistance(a, b), 3.0 - 0.8, 1e-12);
  EXPECT_EQ(Distance(a, Primitive::Sphere(Vec3(0.5, 0, 0), 0.3)), 0.0);  // overlapping
}

TEST(DistanceTest, AxisAlignedBoxesByHand) {
  Transform X;
  const auto a = Primitive::Box(X, Vec3(2, 2, 2));  // [-1, 1]^3
  X.p = Vec3(4, 5, 1);
  const auto b = Primitive::Box(X, Vec3(2, 2, 2));           // [3, 5] x [4, 6] x [0, 2]
  EXPECT_NEAR(Distance(a, b), std::hypot(2.0, 3.0), 1e-12);  // gaps 2, 3, 0
  X.p = Vec3(1.5, 0, 0);
  EXPECT_EQ(Distance(a, Primitive::Box(X, Vec3(2, 2, 2))), 0.0);
}

TEST(DistanceTest, GjkMatchesClosedFormsForSpheresAgainstBoxesAndCylinders) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.05, 0.5);
  for (int i = 0; i < 500; ++i) {
    const auto box = Primitive::Box(RandomPose(&rng, 1.0), Vec3(u(rng), u(rng), u(rng)) * 2.0);
    const auto cyl = Primitive::Cylinder(RandomPose(&rng, 1.0), u(rng), 2.0 * u(rng));
    const auto sph = Primitive::Sphere(RandomPose(&rng, 2.0).p, 0.5 * u(rng));
    const double d_box = Distance(sph, box);
    const double d_cyl = Distance(cyl, sph);
    EXPECT_NEAR(GjkDistance(sph, box), d_box, 1e-9) << i;
    EXPECT_NEAR(GjkDistance(cyl, sph), d_cyl, 1e-9) << i;
    // The closed forms themselves against an independent formula.
    EXPECT_NEAR(d_box, std::max(0.0, PointBox(sph.X_WG.p, box) - sph.radius), 1e-12);
  }
}

TEST(DistanceTest, RotatedBoxesMatchVertexFaceAndEdgeEdgeReference) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.05, 0.4);
  int separated = 0;
  for (int i = 0; i < 300; ++i) {
    const auto a = Primitive::Box(RandomPose(&rng, 0.2), 2.0 * Vec3(u(rng), u(rng), u(rng)));
    const auto b = Primitive::Box(RandomPose(&rng, 1.5), 2.0 * Vec3(u(rng), u(rng), u(rng)));
    const double d = Distance(a, b);
    const double ref = BoxBoxReference(a, b);
    EXPECT_EQ(d > 0.0, Separated(a, b)) << i;
    if (d > 0.0) {
      ++separated;
      EXPECT_NEAR(d, ref, 1e-8) << i;
    }
  }
  EXPECT_GT(separated, 200);
}

TEST(DistanceTest, CylinderPairsAgreeWithDenseSampling) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.05, 0.3);
  for (int i = 0; i < 20; ++i) {
    const auto cyl = Primitive::Cylinder(RandomPose(&rng, 0.1), u(rng), 2.0 * u(rng));
    const auto box = Primitive::Box(RandomPose(&rng, 1.2), 2.0 * Vec3(u(rng), u(rng), u(rng)));
    const auto vcyl =
        Primitive::Cylinder(Transform{core::Mat3::Identity(), RandomPose(&rng, 1.2).p}, u(rng), 2.0 * u(rng));
    const double d_box = Distance(cyl, box);
    const double s_box = SampledCylinder(cyl, [&](const Vec3& x) { return PointBox(x, box); });
    if (s_box > 0.0) {
      EXPECT_LE(d_box, s_box + 1e-9) << i;   // exact distance is a lower bound of any sampled pair
      EXPECT_NEAR(d_box, s_box, 2e-3) << i;  // and the sampling is dense enough to come within 2 mm
    }
    const double d_cyl = Distance(cyl, vcyl);
    const double s_cyl = SampledCylinder(cyl, [&](const Vec3& x) {
      const Vec3 p = x - vcyl.X_WG.p;
      return std::hypot(std::max(0.0, std::hypot(p.x(), p.y()) - vcyl.radius),
                        std::max(0.0, std::fabs(p.z()) - vcyl.half_length));
    });
    if (s_cyl > 0.0) {
      EXPECT_LE(d_cyl, s_cyl + 1e-9) << i;
      EXPECT_NEAR(d_cyl, s_cyl, 2e-3) << i;
    }
  }
}

TEST(DistanceTest, CylinderEndToBoxFaceByHand) {
  // Vertical cylinder (r 0.1, length 0.4) centred at z = 1 above the unit box [-0.5, 0.5]^3: gap 1 - 0.2 - 0.5.
  Transform Xc;
  Xc.p = Vec3(0.1, -0.2, 1.0);
  const auto cyl = Primitive::Cylinder(Xc, 0.1, 0.4);
  const auto box = Primitive::Box(Transform{}, Vec3(1, 1, 1));
  EXPECT_NEAR(Distance(cyl, box), 0.3, 1e-9);
  // Cylinder lying along x beside the box: side distance.
  Transform Xs;
  Xs.R = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY()).toRotationMatrix();
  Xs.p = Vec3(0.0, 0.9, 0.0);
  EXPECT_NEAR(Distance(Primitive::Cylinder(Xs, 0.1, 0.4), box), 0.3, 1e-9);
}

}  // namespace
}  // namespace strider::sim
