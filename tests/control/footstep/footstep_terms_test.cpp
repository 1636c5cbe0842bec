// SPDX-License-Identifier: MIT
// Distances and residual blocks of the footstep planner: values against brute force, Jacobians against central
// finite differences.
#include "control/footstep/footstep_terms.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "control/footstep/footstep_geometry.hpp"

namespace strider::footstep {
namespace {

using geom::Polygon;

constexpr double kH = 1e-6;  // central-difference step [m]

Polygon MakePolygon(std::mt19937& rng, int kind, const Vec2& centre) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Vec2 pts[8];
  int n = 0;
  if (kind == 0) {
    pts[n++] = centre;
  } else if (kind == 1) {
    pts[n++] = centre;
    pts[n++] = centre + 0.4 * Vec2(u(rng), u(rng));
  } else {
    const double hx = 0.1 + 0.2 * std::abs(u(rng)), hy = 0.1 + 0.2 * std::abs(u(rng));
    const Vec2 d = kind == 3 ? Vec2(0.3 * u(rng), 0.3 * u(rng)) : Vec2(0.0, 0.0);
    for (int k = 0; k < (kind == 3 ? 2 : 1); ++k) {
      const Vec2 c = centre + (k == 0 ? Vec2::Zero() : d);
      pts[n++] = c + Vec2(-hx, -hy);
      pts[n++] = c + Vec2(hx, -hy);
      pts[n++] = c + Vec2(hx, hy);
      pts[n++] = c + Vec2(-hx, hy);
    }
  }
  return geom::ConvexHull(pts, n);
}

bool InsidePolygon(const Polygon& P, const Vec2& q) {
  if (P.n < 3) return false;
  for (int k = 0; k < P.n; ++k) {
    const Vec2 a = P.v[static_cast<std::size_t>(k)], b = P.v[static_cast<std::size_t>((k + 1) % P.n)];
    if ((b.x() - a.x()) * (q.y() - a.y()) - (b.y() - a.y()) * (q.x() - a.x()) < 0.0) return false;
  }
  return true;
}

// Brute force: min over segment samples of the distance to the polygon (0 inside).
double BruteDistance(const Vec2& a, const Vec2& b, const Polygon& P) {
  double best = 1e9;
  const int ns = 4000;
  for (int i = 0; i <= ns; ++i) {
    const Vec2 q = a + (b - a) * (static_cast<double>(i) / ns);
    if (InsidePolygon(P, q)) return 0.0;
    for (int k = 0; k < (P.n == 1 ? 1 : (P.n == 2 ? 1 : P.n)); ++k) {
      double t;
      Vec2 c;
      const double d = P.n == 1 ? (q - P.v[0]).norm()
                                : geom::PointSegmentDistance(q, P.v[static_cast<std::size_t>(k)],
                                                             P.v[static_cast<std::size_t>((k + 1) % P.n)], &t, &c);
      best = std::min(best, d);
    }
  }
  return best;
}

TEST(FootstepGeometryTest, ConvexHullOfASweptBoxIsACounterClockwiseHexagonContainingAllCorners) {
  Vec2 pts[8] = {{0, 0}, {1, 0}, {1, 0.5}, {0, 0.5}, {0.3, 0.2}, {1.3, 0.2}, {1.3, 0.7}, {0.3, 0.7}};
  const Polygon P = geom::ConvexHull(pts, 8);
  ASSERT_EQ(P.n, 6);
  for (int k = 0; k < P.n; ++k) {  // counter-clockwise: every corner on the left of (or on) every edge
    const Vec2 a = P.v[static_cast<std::size_t>(k)], b = P.v[static_cast<std::size_t>((k + 1) % P.n)];
    for (const Vec2& q : pts) EXPECT_GE((b.x() - a.x()) * (q.y() - a.y()) - (b.y() - a.y()) * (q.x() - a.x()), -1e-12);
  }
  Vec2 same[2] = {{1, 2}, {1, 2}};
  EXPECT_EQ(geom::ConvexHull(same, 2).n, 1);
  Vec2 line[3] = {{0, 0}, {1, 1}, {2, 2}};
  EXPECT_EQ(geom::ConvexHull(line, 3).n, 2);
}

TEST(FootstepGeometryTest, SeparatedSegmentPolygonDistanceMatchesBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Polygon P = MakePolygon(rng, trial % 4, Vec2(0.0, 0.0));
    const Vec2 a(u(rng), u(rng)), b = a + 0.5 * Vec2(u(rng), u(rng));
    const double d = geom::SegmentPolygonSignedDistance(a, b, P).d;
    const double ref = BruteDistance(a, b, P);
    if (ref < 2e-3) {
      // Overlapping (or crossing segments, which the samples only approach): minus the penetration depth.
      EXPECT_LE(d, ref + 2e-4) << trial;
      continue;
    }
    ++checked;
    EXPECT_NEAR(d, ref, 2e-4) << trial;  // brute force resolves 0.5 m / 4000
  }
  EXPECT_GT(checked, 150);
}

TEST(FootstepGeometryTest, SignedDistanceGradientMatchesFiniteDifferencesSeparatedAndOverlapping) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int overlapping = 0;
  for (int trial = 0; trial < 600; ++trial) {
    const Polygon P = MakePolygon(rng, trial % 4, Vec2(0.0, 0.0));
    const Vec2 a(0.6 * u(rng), 0.6 * u(rng));
    const Vec2 b = (trial % 7 == 0) ? a : Vec2(a + 0.5 * Vec2(u(rng), u(rng)));
    const geom::SegmentDistance s = geom::SegmentPolygonSignedDistance(a, b, P);
    if (s.d < 0.0) ++overlapping;
    for (int c = 0; c < 4; ++c) {
      Vec2 ap = a, am = a, bp = b, bm = b;
      const bool on_a = c < 2;
      if (a == b) {  // a point: move both ends together, the gradient is split between them
        ap[c % 2] += kH;
        am[c % 2] -= kH;
        bp = ap;
        bm = am;
      } else if (on_a) {
        ap[c % 2] += kH;
        am[c % 2] -= kH;
      } else {
        bp[c % 2] += kH;
        bm[c % 2] -= kH;
      }
      const double fd = (geom::SegmentPolygonSignedDistance(ap, bp, P).d -
                         geom::SegmentPolygonSignedDistance(am, bm, P).d) / (2.0 * kH);
      const double an = a == b ? s.grad_a[c % 2] + s.grad_b[c % 2] : (on_a ? s.grad_a[c % 2] : s.grad_b[c % 2]);
      EXPECT_NEAR(an, fd, 1e-5) << "trial " << trial << " coord " << c << " d " << s.d;
    }
  }
  EXPECT_GT(overlapping, 50);  // the penetration branch is exercised
}

TEST(FootstepGeometryTest, CombinedDistanceIsContinuousAcrossTheVerticalCases) {
  double dd;
  EXPECT_DOUBLE_EQ(geom::CombineHorizontalVertical(0.3, 0.4, &dd), 0.5);
  EXPECT_DOUBLE_EQ(dd, 0.6);
  EXPECT_DOUBLE_EQ(geom::CombineHorizontalVertical(0.3, -0.1, &dd), 0.3);
  EXPECT_DOUBLE_EQ(dd, 1.0);
  EXPECT_DOUBLE_EQ(geom::CombineHorizontalVertical(-0.2, 0.4, &dd), 0.4);
  EXPECT_DOUBLE_EQ(dd, 0.0);
  EXPECT_NEAR(geom::CombineHorizontalVertical(1e-12, 0.4, &dd), 0.4, 1e-12);
  EXPECT_DOUBLE_EQ(geom::CombineHorizontalVertical(-0.2, -0.1, &dd), -0.1);
}

// ---- residual blocks ------------------------------------------------------------------------------------------

ContactGeom Geom(std::uint8_t foot, double yaw, double z = 0.0) {
  ContactGeom g;
  g.foot = foot;
  g.cos_yaw = std::cos(yaw);
  g.sin_yaw = std::sin(yaw);
  g.z = z;
  return g;
}

TEST(FootstepTermsTest, BarrierSlopeMatchesFiniteDifferencesAndStaysFiniteFarOut) {
  for (double v : {1e-4, 0.01, 0.1, 0.5, 1.9, 2.5, 40.0}) {
    double d, dp, dm;
    const double phi = Barrier(v, 10.0, 1e-3, &d);
    const double fd = (Barrier(v + kH, 10.0, 1e-3, &dp) - Barrier(v - kH, 10.0, 1e-3, &dm)) / (2.0 * kH);
    EXPECT_NEAR(d, fd, 1e-6 * std::abs(fd) + 1e-6) << v;
    EXPECT_TRUE(std::isfinite(phi));
  }
  double d;
  EXPECT_NEAR(Barrier(1e-9, 10.0, 1e-3, &d), 1e-6, 1e-9);  // starts with slope 1 / sigma
  EXPECT_NEAR(d, 1e3, 1e-3);
}

TEST(FootstepTermsTest, PriorJacobianMatchesFiniteDifferences) {
  FootstepConfig c;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    ContactGeom g = Geom(core::kLeft, 3.0 * u(rng));
    g.p_ref = Vec2(u(rng), u(rng));
    const Vec2 p(u(rng), u(rng));
    Mat2 J;
    (void)PriorResidual(c, g, p, &J);
    for (int k = 0; k < 2; ++k) {
      Vec2 pp = p, pm = p;
      pp[k] += kH;
      pm[k] -= kH;
      const Vec2 fd = (PriorResidual(c, g, pp) - PriorResidual(c, g, pm)) / (2.0 * kH);
      EXPECT_NEAR((J.col(k) - fd).norm(), 0.0, 1e-7);
    }
  }
}

TEST(FootstepTermsTest, RelativeDistanceJacobianMatchesFiniteDifferencesOnEverySide) {
  FootstepConfig c;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int outside = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const std::uint8_t foot = trial % 2 == 0 ? core::kLeft : core::kRight;
    const ContactGeom g = Geom(foot, 3.0 * u(rng));
    const Vec2 pi(u(rng), u(rng));
    const Vec2 pn = pi + 0.6 * Vec2(u(rng), u(rng));
    Mat2 Ji, Jn;
    const Vec2 e = RelativeDistanceResidual(c, g, pi, pn, &Ji, &Jn);
    if (e.squaredNorm() > 0.0) ++outside;
    for (int k = 0; k < 4; ++k) {
      Vec2 pip = pi, pim = pi, pnp = pn, pnm = pn;
      (k < 2 ? pip : pnp)[k % 2] += kH;
      (k < 2 ? pim : pnm)[k % 2] -= kH;
      Mat2 d1, d2;
      const Vec2 fd =
          (RelativeDistanceResidual(c, g, pip, pnp, &d1, &d2) - RelativeDistanceResidual(c, g, pim, pnm, &d1, &d2)) /
          (2.0 * kH);
      const Vec2 an = k < 2 ? Vec2(Ji.col(k % 2)) : Vec2(Jn.col(k % 2));
      EXPECT_NEAR((an - fd).norm(), 0.0, 1e-4 * (1.0 + fd.norm())) << trial << " " << k;
    }
  }
  EXPECT_GT(outside, 200);
}

TEST(FootstepTermsTest, RelativeDistanceIsExactlyZeroInsideTheMirroredBounds) {
  FootstepConfig c;
  Mat2 Ji, Jn;
  // Left foot at the origin heading +x: the next (right) foot 0.2 ahead and 0.2 to the right.
  EXPECT_EQ(RelativeDistanceResidual(c, Geom(core::kLeft, 0.0), Vec2(0, 0), Vec2(0.2, -0.2), &Ji, &Jn).norm(), 0.0);
  EXPECT_EQ(Ji.norm(), 0.0);
  // Right foot: the next (left) foot on the left.
  EXPECT_EQ(RelativeDistanceResidual(c, Geom(core::kRight, 0.0), Vec2(0, 0), Vec2(0.2, 0.2), &Ji, &Jn).norm(), 0.0);
  // Wrong side (crossing): positive residual on y.
  EXPECT_GT(std::abs(RelativeDistanceResidual(c, Geom(core::kLeft, 0.0), Vec2(0, 0), Vec2(0.2, 0.2), &Ji, &Jn).y()),
            1.0);
  // Same pair rotated by the heading: still inside.
  const double yaw = 1.1;
  const Vec2 d(0.2 * std::cos(yaw) + 0.2 * std::sin(yaw), 0.2 * std::sin(yaw) - 0.2 * std::cos(yaw));
  EXPECT_EQ(RelativeDistanceResidual(c, Geom(core::kLeft, yaw), Vec2(1, 1), Vec2(1, 1) + d, &Ji, &Jn).norm(), 0.0);
  EXPECT_EQ(RelativeDistanceViolation(c, Geom(core::kLeft, yaw), Vec2(1, 1), Vec2(1, 1) + d), 0.0);
}

ObstacleFootprint Footprint(int shape, const Vec2& c0, const Vec2& c1, double r, double zc, double half_h) {
  ObstacleFootprint f;
  Vec2 pts[8];
  int n = 0;
  if (shape == 2) {  // box with half extents (r, 0.7 r)
    for (const Vec2& c : {c0, c1}) {
      pts[n++] = c + Vec2(-r, -0.7 * r);
      pts[n++] = c + Vec2(r, -0.7 * r);
      pts[n++] = c + Vec2(r, 0.7 * r);
      pts[n++] = c + Vec2(-r, 0.7 * r);
    }
    f.radius = 0.0;
  } else {
    pts[n++] = c0;
    pts[n++] = c1;
    f.radius = r;
  }
  f.sphere = shape == 0;
  f.poly = geom::ConvexHull(pts, n);
  f.z_lo = zc - (f.sphere ? 0.0 : half_h);
  f.z_hi = zc + (f.sphere ? 0.0 : half_h);
  Vec2 c = Vec2::Zero();
  for (int k = 0; k < f.poly.n; ++k) c += f.poly.v[static_cast<std::size_t>(k)];
  c /= f.poly.n;
  double br = 0.0;
  for (int k = 0; k < f.poly.n; ++k) br = std::max(br, (f.poly.v[static_cast<std::size_t>(k)] - c).norm());
  f.bound_c = c;
  f.bound_r = br + f.radius;
  return f;
}

TEST(FootstepTermsTest, CollisionJacobianMatchesFiniteDifferencesForEveryPrimitiveAndShape) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int active = 0;
  for (bool whole_body : {true, false}) {
    FootstepConfig c;
    c.whole_body = whole_body;
    for (int trial = 0; trial < 600; ++trial) {
      const int shape = trial % 3;
      const bool moving = (trial / 3) % 2 == 1;
      const Vec2 c0(0.6 + 0.3 * u(rng), 0.3 * u(rng));
      const Vec2 c1 = moving ? Vec2(c0 + 0.3 * Vec2(u(rng), u(rng))) : c0;
      const double r = 0.15 + 0.15 * std::abs(u(rng));
      // Obstacles on the ground and floating above the legs (vertical gap branch).
      const double zc = trial % 5 == 0 ? 1.0 : r;
      const ObstacleFootprint f = Footprint(shape, c0, c1, r, zc, r);
      const ContactGeom gj = Geom(core::kLeft, 0.3 * u(rng)), g1 = Geom(core::kRight, 0.0), g2 = Geom(core::kLeft, 0.0);
      const Vec2 p2(0.2 * u(rng), 0.1), p1(0.3 + 0.2 * u(rng), -0.1), pj(0.6 + 0.4 * u(rng), 0.3 * u(rng));
      for (int k = 0; k < NumPrimitives(c); ++k) {
        const Primitive pk = static_cast<Primitive>(k);
        Vec2 J0, J1, J2;
        const double e = CollisionResidual(pk, c, gj, g1, g2, pj, p1, p2, f, &J0, &J1, &J2);
        if (e > 0.0) ++active;
        const Vec2 p[3] = {pj, p1, p2};
        const Vec2 J[3] = {J0, J1, J2};
        for (int which = 0; which < 3; ++which) {
          for (int ax = 0; ax < 2; ++ax) {
            Vec2 pp[3] = {p[0], p[1], p[2]}, pm[3] = {p[0], p[1], p[2]};
            pp[which][ax] += kH;
            pm[which][ax] -= kH;
            Vec2 a, b, d;
            const double fd = (CollisionResidual(pk, c, gj, g1, g2, pp[0], pp[1], pp[2], f, &a, &b, &d) -
                               CollisionResidual(pk, c, gj, g1, g2, pm[0], pm[1], pm[2], f, &a, &b, &d)) /
                              (2.0 * kH);
            EXPECT_NEAR(J[which][ax], fd, 1e-4 * (1.0 + std::abs(fd)))
                << "wb " << whole_body << " trial " << trial << " prim " << k << " contact " << which;
          }
        }
      }
    }
  }
  EXPECT_GT(active, 600);
}

TEST(FootstepTermsTest, CollisionIsZeroBeyondTheThresholdAndTheLowerBoundNeverExceedsTheDistance) {
  FootstepConfig c;
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const ContactGeom g = Geom(core::kLeft, 0.0), g1 = Geom(core::kRight, 0.0), g2 = Geom(core::kLeft, 0.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const int shape = trial % 3;
    const Vec2 c0(2.0 * u(rng), 2.0 * u(rng));
    const ObstacleFootprint f = Footprint(shape, c0, c0 + 0.2 * Vec2(u(rng), u(rng)), 0.2, 0.3 + u(rng), 0.3);
    const Vec2 pj(0.5 * u(rng), 0.5 * u(rng)), p1(0.5 * u(rng), 0.5 * u(rng)), p2(0.5 * u(rng), 0.5 * u(rng));
    for (int k = 0; k < kNumPrimitives; ++k) {
      const Primitive pk = static_cast<Primitive>(k);
      Vec2 a, b, d;
      const double dist = PrimitiveDistance(pk, c, g, g1, g2, pj, p1, p2, f, &a, &b, &d);
      const double lb = PrimitiveDistanceLowerBound(pk, c, g, g1, g2, pj, p1, p2, f);
      if (lb > 0.0) {
        EXPECT_LE(lb, dist + 1e-12) << trial << " " << k;
      }
      const double e = CollisionResidual(pk, c, g, g1, g2, pj, p1, p2, f, &a, &b, &d);
      if (dist >= c.d_th_m + c.collision_margin_m) {
        EXPECT_EQ(e, 0.0);
        EXPECT_EQ(a.norm() + b.norm() + d.norm(), 0.0);
      } else {
        EXPECT_NEAR(e, (c.d_th_m + c.collision_margin_m - dist) / c.collision_sigma_m, 1e-9);
      }
    }
  }
}

}  // namespace
}  // namespace strider::footstep
