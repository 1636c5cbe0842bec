// SPDX-License-Identifier: MIT
// Distance between convex primitives: closed forms for sphere pairs, and GJK (Gilbert-Johnson-Keerthi, with the
// Voronoi-region closest-point tests on the simplex) on the Minkowski difference of the core shapes otherwise.
#include "sim_hal/world/distance.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace strider::sim {
namespace {

using core::Vec3;

// ---- closed forms (point to primitive), in the primitive's frame ------------------------------------------------

double PointBoxDistance(const Vec3& p_W, const Primitive& box) {
  const Vec3 p = box.X_WG.R.transpose() * (p_W - box.X_WG.p);
  const Vec3 d = (p.cwiseAbs() - box.half_extents).cwiseMax(0.0);
  return d.norm();
}

double PointCylinderDistance(const Vec3& p_W, const Primitive& cyl) {
  const Vec3 p = cyl.X_WG.R.transpose() * (p_W - cyl.X_WG.p);
  const double dr = std::max(0.0, std::hypot(p.x(), p.y()) - cyl.radius);
  const double dz = std::max(0.0, std::fabs(p.z()) - cyl.half_length);
  return std::hypot(dr, dz);
}

// ---- GJK ----------------------------------------------------------------------------------------------------------

// Core shape of a primitive: a sphere is its centre point with the radius as a margin.
double Margin(const Primitive& s) { return s.type == core::ShapeType::kSphere ? s.radius : 0.0; }

// Support point of the core shape in world direction d (the farthest point along d).
Vec3 Support(const Primitive& s, const Vec3& d_W) {
  switch (s.type) {
    case core::ShapeType::kSphere:
      return s.X_WG.p;
    case core::ShapeType::kBox: {
      const Vec3 d = s.X_WG.R.transpose() * d_W;
      const Vec3 p(d.x() >= 0.0 ? s.half_extents.x() : -s.half_extents.x(),
                   d.y() >= 0.0 ? s.half_extents.y() : -s.half_extents.y(),
                   d.z() >= 0.0 ? s.half_extents.z() : -s.half_extents.z());
      return s.X_WG * p;
    }
    case core::ShapeType::kCylinder: {
      const Vec3 d = s.X_WG.R.transpose() * d_W;
      const double n = std::hypot(d.x(), d.y());
      Vec3 p(0.0, 0.0, d.z() >= 0.0 ? s.half_length : -s.half_length);
      if (n > 0.0) {
        p.x() = s.radius * d.x() / n;
        p.y() = s.radius * d.y() / n;
      }
      return s.X_WG * p;
    }
  }
  return s.X_WG.p;
}

// The simplex of GJK: up to 4 points of the Minkowski difference A - B.
struct Simplex {
  std::array<Vec3, 4> p{Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  int n = 0;
};

// Closest point to the origin on segment (a, b); reduces the simplex to the supporting vertices.
Vec3 ClosestOnSegment(Simplex* s, int ia, int ib) {
  const Vec3 a = s->p[static_cast<std::size_t>(ia)];
  const Vec3 b = s->p[static_cast<std::size_t>(ib)];
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? -a.dot(ab) / len2 : 0.0;
  if (t <= 0.0) {
    s->p[0] = a;
    s->n = 1;
    return a;
  }
  if (t >= 1.0) {
    s->p[0] = b;
    s->n = 1;
    return b;
  }
  s->p[0] = a;
  s->p[1] = b;
  s->n = 2;
  return a + t * ab;
}

// Closest point to the origin on triangle (a, b, c) by its Voronoi regions (vertex, edge, face); reduces the
// simplex to the supporting vertices. Degenerate (collinear) triangles fall back to their best edge. The vertices
// are taken by value because callers pass elements of s->p, which are overwritten here.
Vec3 ClosestOnTriangle(Simplex* s, const Vec3 a, const Vec3 b, const Vec3 c) {
  const Vec3 ab = b - a;
  const Vec3 ac = c - a;
  const double d1 = -ab.dot(a);
  const double d2 = -ac.dot(a);
  if (d1 <= 0.0 && d2 <= 0.0) {
    s->p[0] = a;
    s->n = 1;
    return a;
  }
  const double d3 = -ab.dot(b);
  const double d4 = -ac.dot(b);
  if (d3 >= 0.0 && d4 <= d3) {
    s->p[0] = b;
    s->n = 1;
    return b;
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double t = d1 / (d1 - d3);
    s->p[0] = a;
    s->p[1] = b;
    s->n = 2;
    return a + t * ab;
  }
  const double d5 = -ab.dot(c);
  const double d6 = -ac.dot(c);
  if (d6 >= 0.0 && d5 <= d6) {
    s->p[0] = c;
    s->n = 1;
    return c;
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double t = d2 / (d2 - d6);
    s->p[0] = a;
    s->p[1] = c;
    s->n = 2;
    return a + t * ac;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    s->p[0] = b;
    s->p[1] = c;
    s->n = 2;
    return b + t * (c - b);
  }
  const double sum = va + vb + vc;
  if (!(std::fabs(sum) > 1e-300)) {
    // Collinear: best of the three edges.
    Simplex best;
    Vec3 vbest = Vec3::Zero();
    double dbest = INFINITY;
    const std::array<std::array<Vec3, 2>, 3> edges = {{{a, b}, {b, c}, {a, c}}};
    for (const auto& e : edges) {
      Simplex t;
      t.p[0] = e[0];
      t.p[1] = e[1];
      t.n = 2;
      const Vec3 v = ClosestOnSegment(&t, 0, 1);
      if (v.squaredNorm() < dbest) {
        dbest = v.squaredNorm();
        vbest = v;
        best = t;
      }
    }
    *s = best;
    return vbest;
  }
  const double v = vb / sum;
  const double w = vc / sum;
  s->p[0] = a;
  s->p[1] = b;
  s->p[2] = c;
  s->n = 3;
  return a + v * ab + w * ac;
}

// Closest point of the tetrahedron to the origin; *inside = true when the origin is inside (distance 0).
Vec3 ClosestOnTetrahedron(Simplex* s, bool* inside) {
  const std::array<Vec3, 4> p = s->p;
  // Faces (i, j, k) with opposite vertex l.
  constexpr int kFaces[4][4] = {{0, 1, 2, 3}, {0, 2, 3, 1}, {0, 3, 1, 2}, {1, 3, 2, 0}};
  *inside = true;
  double dbest = INFINITY;
  Vec3 vbest = Vec3::Zero();
  Simplex best = *s;
  for (const auto& f : kFaces) {
    const Vec3& a = p[static_cast<std::size_t>(f[0])];
    const Vec3& b = p[static_cast<std::size_t>(f[1])];
    const Vec3& c = p[static_cast<std::size_t>(f[2])];
    const Vec3& d = p[static_cast<std::size_t>(f[3])];
    const Vec3 n = (b - a).cross(c - a);
    const double side_origin = -n.dot(a);
    const double side_d = n.dot(d - a);
    // Origin strictly on the other side of the face than the opposite vertex (or a flat tetrahedron): the face is
    // a candidate for the closest feature.
    const bool outside = side_origin * side_d < 0.0 || std::fabs(side_d) <= 1e-14 * (n.norm() + 1e-300);
    if (!outside) continue;
    *inside = false;
    Simplex t;
    const Vec3 v = ClosestOnTriangle(&t, a, b, c);
    if (v.squaredNorm() < dbest) {
      dbest = v.squaredNorm();
      vbest = v;
      best = t;
    }
  }
  if (*inside) return Vec3::Zero();
  *s = best;
  return vbest;
}

// Adds the newest point (already at s->p[s->n - 1]) and returns the closest point of the new simplex to the origin.
Vec3 ReduceSimplex(Simplex* s, bool* inside) {
  *inside = false;
  switch (s->n) {
    case 1:
      return s->p[0];
    case 2:
      return ClosestOnSegment(s, 0, 1);
    case 3:
      return ClosestOnTriangle(s, s->p[0], s->p[1], s->p[2]);
    default:
      return ClosestOnTetrahedron(s, inside);
  }
}

}  // namespace

Primitive Primitive::Sphere(const Vec3& p_WC, double r) {
  Primitive s;
  s.type = core::ShapeType::kSphere;
  s.X_WG.p = p_WC;
  s.radius = r;
  return s;
}

Primitive Primitive::Cylinder(const core::Transform& X_WG, double r, double length) {
  Primitive s;
  s.type = core::ShapeType::kCylinder;
  s.X_WG = X_WG;
  s.radius = r;
  s.half_length = 0.5 * length;
  return s;
}

Primitive Primitive::Box(const core::Transform& X_WG, const Vec3& size) {
  Primitive s;
  s.type = core::ShapeType::kBox;
  s.X_WG = X_WG;
  s.half_extents = 0.5 * size;
  return s;
}

Primitive Primitive::FromCollision(const core::CollisionDesc& c, const core::Transform& X_WB) {
  const core::Transform X_WG = X_WB * c.X_BG;
  switch (c.type) {
    case core::ShapeType::kSphere:
      return Sphere(X_WG.p, c.size.x());
    case core::ShapeType::kCylinder:
      return Cylinder(X_WG, c.size.x(), c.size.y());
    case core::ShapeType::kBox:
      return Box(X_WG, c.size);
  }
  return Sphere(X_WG.p, c.size.x());
}

double Primitive::bounding_radius() const {
  switch (type) {
    case core::ShapeType::kSphere:
      return radius;
    case core::ShapeType::kCylinder:
      return std::hypot(radius, half_length);
    case core::ShapeType::kBox:
      return half_extents.norm();
  }
  return 0.0;
}

double GjkDistance(const Primitive& a, const Primitive& b) noexcept {
  constexpr int kMaxIterations = 128;
  constexpr double kRelTol = 1e-10;  // relative gap between the upper bound |v| and the lower bound v.w / |v|
  const double margin = Margin(a) + Margin(b);
  // Start from the support point of A - B towards the origin as seen from the centres; the simplex must contain v so
  // that |v| decreases strictly from here on.
  Simplex s;
  const Vec3 d0 = a.X_WG.p - b.X_WG.p;
  if (d0.squaredNorm() == 0.0) return 0.0;  // the centres coincide: overlap
  Vec3 v = Support(a, -d0) - Support(b, d0);
  s.p[0] = v;
  s.n = 1;
  double vv = v.squaredNorm();
  if (vv <= 1e-24) return 0.0;
  for (int it = 0; it < kMaxIterations; ++it) {
    const Vec3 w = Support(a, -v) - Support(b, v);
    // w is the support point of A - B along -v: v.w / |v| is a lower bound of the core distance.
    if (vv - v.dot(w) <= kRelTol * vv) break;
    bool duplicate = false;
    for (int i = 0; i < s.n; ++i)
      if ((s.p[static_cast<std::size_t>(i)] - w).squaredNorm() <= 1e-24 * (1.0 + vv)) duplicate = true;
    if (duplicate) break;
    s.p[static_cast<std::size_t>(s.n++)] = w;
    bool inside = false;
    const Vec3 v_new = ReduceSimplex(&s, &inside);
    if (inside) return 0.0;
    const double vv_new = v_new.squaredNorm();
    if (vv_new <= 1e-24) return 0.0;  // touching (to 1e-12 m)
    if (vv_new >= vv) break;          // no progress: numerical floor reached
    v = v_new;
    vv = vv_new;
  }
  return std::max(0.0, std::sqrt(vv) - margin);
}

double Distance(const Primitive& a, const Primitive& b) noexcept {
  using core::ShapeType;
  if (a.type == ShapeType::kSphere && b.type == ShapeType::kSphere)
    return std::max(0.0, (a.X_WG.p - b.X_WG.p).norm() - a.radius - b.radius);
  if (a.type == ShapeType::kSphere || b.type == ShapeType::kSphere) {
    const Primitive& sphere = a.type == ShapeType::kSphere ? a : b;
    const Primitive& other = a.type == ShapeType::kSphere ? b : a;
    const double d = other.type == ShapeType::kBox ? PointBoxDistance(sphere.X_WG.p, other)
                                                   : PointCylinderDistance(sphere.X_WG.p, other);
    return std::max(0.0, d - sphere.radius);
  }
  return GjkDistance(a, b);
}

}  // namespace strider::sim
