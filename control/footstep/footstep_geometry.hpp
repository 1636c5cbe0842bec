// SPDX-License-Identifier: MIT
// Exact signed distances, with analytic gradients, between a robot column (segment ⊕ disk, extruded vertically)
// and an obstacle (sphere, vertical cylinder or box, possibly swept along its predicted motion).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <limits>

namespace strider::footstep::geom {

using Vec2 = Eigen::Vector2d;

inline constexpr int kMaxPolygonVertices = 6;  ///< a box swept by a translation is a hexagon

/// Convex polygon in the horizontal plane of W, counter-clockwise, 1..6 vertices (1 = point, 2 = segment).
struct Polygon {
  int n = 0;
  std::array<Vec2, kMaxPolygonVertices> v{};
};

/// Signed distance between a segment [a, b] and a convex polygon, and its gradient with respect to a and b.
struct SegmentDistance {
  double d = 0.0;             ///< > 0: Euclidean distance; <= 0: minus the penetration depth [m]
  Vec2 grad_a = Vec2::Zero();
  Vec2 grad_b = Vec2::Zero();
};

/// min / max without libm's NaN handling (inputs are validated finite; std::fmin/fmax are not inlined). @rt safe
inline double Min(double a, double b) noexcept { return a < b ? a : b; }
inline double Max(double a, double b) noexcept { return a < b ? b : a; }

/// Convex hull (counter-clockwise, collinear points dropped) of up to 8 points; returns the polygon with at most
/// kMaxPolygonVertices vertices (hulls of a rectangle and its translate never exceed 6). @rt safe
inline Polygon ConvexHull(const Vec2* pts, int count) noexcept {
  // Andrew's monotone chain on a fixed array (insertion sort: count <= 8).
  std::array<Vec2, 8> p{};
  int m = 0;
  for (int i = 0; i < count && i < 8; ++i) p[static_cast<std::size_t>(m++)] = pts[i];
  for (int i = 1; i < m; ++i) {
    const Vec2 key = p[static_cast<std::size_t>(i)];
    int j = i - 1;
    while (j >= 0 && (p[static_cast<std::size_t>(j)].x() > key.x() ||
                      (p[static_cast<std::size_t>(j)].x() == key.x() && p[static_cast<std::size_t>(j)].y() > key.y()))) {
      p[static_cast<std::size_t>(j + 1)] = p[static_cast<std::size_t>(j)];
      --j;
    }
    p[static_cast<std::size_t>(j + 1)] = key;
  }
  // Drop (near-)duplicates.
  int u = 0;
  for (int i = 0; i < m; ++i)
    if (u == 0 || (p[static_cast<std::size_t>(i)] - p[static_cast<std::size_t>(u - 1)]).squaredNorm() > 1e-20)
      p[static_cast<std::size_t>(u++)] = p[static_cast<std::size_t>(i)];
  Polygon out;
  if (u <= 2) {
    out.n = u;
    for (int i = 0; i < u; ++i) out.v[static_cast<std::size_t>(i)] = p[static_cast<std::size_t>(i)];
    return out;
  }
  auto cross = [](const Vec2& o, const Vec2& a, const Vec2& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::array<Vec2, 16> h{};
  int k = 0;
  for (int i = 0; i < u; ++i) {  // lower hull
    while (k >= 2 && cross(h[static_cast<std::size_t>(k - 2)], h[static_cast<std::size_t>(k - 1)],
                           p[static_cast<std::size_t>(i)]) <= 1e-14)
      --k;
    h[static_cast<std::size_t>(k++)] = p[static_cast<std::size_t>(i)];
  }
  for (int i = u - 2, t = k + 1; i >= 0; --i) {  // upper hull
    while (k >= t && cross(h[static_cast<std::size_t>(k - 2)], h[static_cast<std::size_t>(k - 1)],
                           p[static_cast<std::size_t>(i)]) <= 1e-14)
      --k;
    h[static_cast<std::size_t>(k++)] = p[static_cast<std::size_t>(i)];
  }
  const int nh = k - 1;  // last point equals the first
  out.n = nh < kMaxPolygonVertices ? nh : kMaxPolygonVertices;
  if (nh < 3) out.n = nh < 2 ? 1 : 2;  // all points collinear: keep the extreme pair
  for (int i = 0; i < out.n; ++i) out.v[static_cast<std::size_t>(i)] = h[static_cast<std::size_t>(i)];
  return out;
}

/// Distance from p to the segment [a, b]; writes the closest parameter t in [0, 1]. @rt safe
inline double PointSegmentDistance(const Vec2& p, const Vec2& a, const Vec2& b, double* t, Vec2* closest) noexcept {
  const Vec2 ab = b - a;
  const double l2 = ab.squaredNorm();
  double s = 0.0;
  if (l2 > 1e-24) {
    s = (p - a).dot(ab) / l2;
    s = s < 0.0 ? 0.0 : (s > 1.0 ? 1.0 : s);
  }
  *t = s;
  *closest = a + s * ab;
  return (p - *closest).norm();
}

/// Signed distance between the segment [a, b] (a == b allowed: a point) and the convex polygon `poly`, with the
/// gradient with respect to a and b (each [m/m], in W). Separated sets: the exact Euclidean distance (closest pair
/// between an endpoint and a polygon edge or between a polygon vertex and the segment). Overlapping sets: minus the
/// penetration depth, computed with the separating-axis theorem over the edge normals and directions of both sets
/// (exact for convex sets in 2-D). Continuous everywhere, differentiable almost everywhere. @rt safe
inline SegmentDistance SegmentPolygonSignedDistance(const Vec2& a, const Vec2& b, const Polygon& poly) noexcept {
  SegmentDistance out;
  const int n = poly.n;
  const Vec2 ab = b - a;
  const double len = ab.norm();
  const bool seg = len > 1e-9;

  // Fast path: a point obstacle core (static sphere or cylinder). The sets overlap only on the segment itself,
  // where the distance is 0 (a null set), so the Euclidean distance is the signed distance.
  if (n == 1) {
    const Vec2& v = poly.v[0];
    double t = 0.0;
    Vec2 q;
    const double d = seg ? PointSegmentDistance(v, a, b, &t, &q) : (v - a).norm();
    if (!seg) q = a;
    out.d = d;
    if (d > 1e-12) {
      const Vec2 g = (q - v) / d;
      out.grad_a = seg ? Vec2((1.0 - t) * g) : Vec2(0.5 * g);
      out.grad_b = seg ? Vec2(t * g) : Vec2(0.5 * g);
    }
    return out;
  }
  // Fast path: two segments that do not cross (orientation test): min over the four endpoint-segment pairs.
  if (n == 2 && seg) {
    const Vec2 &c = poly.v[0], &e = poly.v[1];
    auto orient = [](const Vec2& o, const Vec2& p, const Vec2& q) {
      return (p.x() - o.x()) * (q.y() - o.y()) - (p.y() - o.y()) * (q.x() - o.x());
    };
    const double o1 = orient(a, b, c), o2 = orient(a, b, e), o3 = orient(c, e, a), o4 = orient(c, e, b);
    const bool cross = ((o1 > 0.0) != (o2 > 0.0)) && ((o3 > 0.0) != (o4 > 0.0));
    if (!cross && (e - c).squaredNorm() > 1e-24) {
      double best = std::numeric_limits<double>::infinity();
      double t = 0.0;
      Vec2 q;
      // endpoints of [a, b] against [c, e]
      for (int k = 0; k < 2; ++k) {
        const Vec2& p = k == 0 ? a : b;
        const double d = PointSegmentDistance(p, c, e, &t, &q);
        if (d < best) {
          best = d;
          const Vec2 g = d > 1e-12 ? Vec2((p - q) / d) : Vec2(Vec2::Zero());
          out.grad_a = k == 0 ? g : Vec2(Vec2::Zero());
          out.grad_b = k == 0 ? Vec2(Vec2::Zero()) : g;
        }
      }
      // endpoints of [c, e] against [a, b]
      for (int k = 0; k < 2; ++k) {
        const Vec2& p = k == 0 ? c : e;
        const double d = PointSegmentDistance(p, a, b, &t, &q);
        if (d < best) {
          best = d;
          const Vec2 g = d > 1e-12 ? Vec2((q - p) / d) : Vec2(Vec2::Zero());
          out.grad_a = (1.0 - t) * g;
          out.grad_b = t * g;
        }
      }
      if (best > 1e-12) {
        out.d = best;
        return out;
      }
      out = SegmentDistance{};
    }
  }

  // ---- separating-axis value: max over axes w of  min_{e in {a,b}} w.e - max_k w.v_k.
  double sat = -std::numeric_limits<double>::infinity();
  int sat_kind = -1;  // 0: polygon axis (constant), 1: robot normal, 2: robot direction
  Vec2 sat_axis = Vec2::Zero();
  double sat_sign = 1.0;
  int sat_e = 0;      // 0 = a, 1 = b
  int sat_v = 0;      // polygon vertex of the max
  auto try_axis = [&](const Vec2& w, int kind, double sign) {
    const double pa = w.dot(a);
    const double pb = w.dot(b);
    int e = 0;
    double pe = pa;
    if (pb < pa) { pe = pb; e = 1; }
    int vk = 0;
    double pv = w.dot(poly.v[0]);
    for (int k = 1; k < n; ++k) {
      const double q = w.dot(poly.v[static_cast<std::size_t>(k)]);
      if (q > pv) { pv = q; vk = k; }
    }
    const double s = pe - pv;
    if (s > sat) { sat = s; sat_kind = kind; sat_axis = w; sat_sign = sign; sat_e = e; sat_v = vk; }
  };
  if (n >= 2) {
    for (int k = 0; k < (n == 2 ? 1 : n); ++k) {
      const Vec2 e = poly.v[static_cast<std::size_t>((k + 1) % n)] - poly.v[static_cast<std::size_t>(k)];
      const double el = e.norm();
      if (!(el > 1e-12)) continue;
      const Vec2 nrm(e.y() / el, -e.x() / el);  // outward for a counter-clockwise polygon
      try_axis(nrm, 0, 1.0);
      if (n == 2) {  // a segment: both normals and both directions
        try_axis(-nrm, 0, 1.0);
        try_axis(e / el, 0, 1.0);
        try_axis(-e / el, 0, 1.0);
      }
    }
  }
  Vec2 u = Vec2::Zero();
  Vec2 m = Vec2::Zero();
  if (seg) {
    u = ab / len;
    m = Vec2(-u.y(), u.x());
    try_axis(m, 1, 1.0);
    try_axis(-m, 1, -1.0);
    try_axis(u, 2, 1.0);
    try_axis(-u, 2, -1.0);
  }
  const bool no_axes = sat_kind < 0;  // point against point

  if (no_axes || sat > 0.0) {
    // ---- separated: exact Euclidean distance.
    double best = std::numeric_limits<double>::infinity();
    auto endpoint_vs_polygon = [&](const Vec2& e, bool is_a) {
      if (n == 1) {
        const Vec2 r = e - poly.v[0];
        const double d = r.norm();
        if (d < best) {
          best = d;
          const Vec2 g = d > 1e-12 ? Vec2(r / d) : Vec2(Vec2::Zero());
          out.grad_a = is_a ? g : Vec2::Zero();
          out.grad_b = is_a ? Vec2::Zero() : g;
        }
        return;
      }
      for (int k = 0; k < (n == 2 ? 1 : n); ++k) {
        double t = 0.0;
        Vec2 q;
        const double d = PointSegmentDistance(e, poly.v[static_cast<std::size_t>(k)],
                                              poly.v[static_cast<std::size_t>((k + 1) % n)], &t, &q);
        if (d < best) {
          best = d;
          const Vec2 g = d > 1e-12 ? Vec2((e - q) / d) : Vec2(Vec2::Zero());
          out.grad_a = is_a ? g : Vec2::Zero();
          out.grad_b = is_a ? Vec2::Zero() : g;
        }
      }
    };
    endpoint_vs_polygon(a, true);
    if (seg) {
      endpoint_vs_polygon(b, false);
      for (int k = 0; k < n; ++k) {
        const Vec2& vk = poly.v[static_cast<std::size_t>(k)];
        double t = 0.0;
        Vec2 q;
        const double d = PointSegmentDistance(vk, a, b, &t, &q);
        if (d < best) {
          best = d;
          const Vec2 g = d > 1e-12 ? Vec2((q - vk) / d) : Vec2(Vec2::Zero());
          out.grad_a = (1.0 - t) * g;
          out.grad_b = t * g;
        }
      }
    } else {
      // A point robot: a and b are the same point; split the gradient between them.
      out.grad_b = 0.5 * out.grad_a;
      out.grad_a = out.grad_b;
    }
    out.d = best;
    return out;
  }

  // ---- overlapping: d = w.(e* - v*) on the active axis w.
  out.d = sat;
  const Vec2& vs = poly.v[static_cast<std::size_t>(sat_v)];
  const Vec2 es = sat_e == 0 ? a : b;
  if (sat_kind == 0) {
    if (seg) {
      (sat_e == 0 ? out.grad_a : out.grad_b) = sat_axis;
    } else {
      out.grad_a = 0.5 * sat_axis;
      out.grad_b = 0.5 * sat_axis;
    }
    return out;
  }
  // Robot axis w = sign * u or sign * m with u = (b - a)/|b - a|: d/db (w.q) = (dw/db)^T q, dw/da = -dw/db,
  // du/db = (I - u u^T)/len, dm/db = R90 (I - u u^T)/len.
  const Vec2 q = es - vs;
  const Eigen::Matrix2d P = Eigen::Matrix2d::Identity() - u * u.transpose();
  Vec2 dq_db;
  if (sat_kind == 2) {
    dq_db = sat_sign * (P * q) / len;
  } else {
    const Vec2 r90t_q(q.y(), -q.x());  // R90^T q with R90 = [0 -1; 1 0]
    dq_db = sat_sign * (P * r90t_q) / len;
  }
  out.grad_a = -dq_db;
  out.grad_b = dq_db;
  (sat_e == 0 ? out.grad_a : out.grad_b) += sat_axis;
  return out;
}

/// Signed vertical gap between the intervals [lo1, hi1] and [lo2, hi2]: > 0 separated, <= 0 overlapping [m].
inline double IntervalGap(double lo1, double hi1, double lo2, double hi2) noexcept {
  const double g1 = lo1 - hi2;
  const double g2 = lo2 - hi1;
  return g1 > g2 ? g1 : g2;
}

/// Signed distance between two product sets (horizontal set × vertical interval) from their horizontal signed
/// distance h and vertical gap g: sqrt(h^2 + g^2) when separated in both, else max(h, g). Writes d(d)/dh. @rt safe
inline double CombineHorizontalVertical(double h, double g, double* dd_dh) noexcept {
  if (h > 0.0 && g > 0.0) {
    const double r = std::sqrt(h * h + g * g);
    *dd_dh = h / r;
    return r;
  }
  if (h >= g) {
    *dd_dh = 1.0;
    return h;
  }
  *dd_dh = 0.0;
  return g;
}

}  // namespace strider::footstep::geom
