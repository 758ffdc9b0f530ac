// surface_normal on a mesh (control/surface_field.hpp, docs/world.md "Mesh surfaces for
// surface_normal"): the smoothed normal field N(p) = sum a w(|p - x|^2) n of a triangle surface.
//
//   - On a flat face N is the face's normal whatever the triangles (the integrand's normal is
//     constant there), and the time derivatives N', N'' are those of N along the motion.
//   - On a tessellated cylinder and sphere, N's direction equals the analytic inward normal within
//     a bound derived from the tessellation: the integral of w n over the true surface lies along
//     the analytic normal by the shape's mirror symmetries, and the mesh's sum differs from it by
//     the quadrature (midpoint rule), the facets' distance from the surface (the sagitta), their
//     area against the surface's, and their normals against the surface's (the chord angle).
//   - A flight inspecting a mesh tank matches the same flight on the analytic cylinder within
//     bounds that follow from that normal bound.
//   - Bad mesh surfaces are refused at load (exit 2, the key named).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "cli_util.hpp"
#include "morpheus/control/surface_field.hpp"
namespace test_surface_field {  // the file's own names (the tests compile in unity batches)

using namespace morpheus;
using namespace morpheus::test;
using Eigen::Vector3d;

namespace {

struct Mesh {
  std::vector<Vector3d> v;
  std::vector<Eigen::Vector3i> t;
};

// A cylinder about z through the origin: n segments, rings at z0 + k dz (k = 0..rings), each quad
// (i, k) as the triangles 2 (k n + i) and 2 (k n + i) + 1, counter-clockwise seen from outside.
Mesh cylinderMesh(double r, int n, double z0, double dz, int rings) {
  Mesh m;
  for (int k = 0; k <= rings; ++k) {
    for (int i = 0; i < n; ++i) {
      const double a = 2.0 * M_PI * i / n;
      m.v.emplace_back(r * std::cos(a), r * std::sin(a), z0 + k * dz);
    }
  }
  for (int k = 0; k < rings; ++k) {
    for (int i = 0; i < n; ++i) {
      const int a = k * n + i, b = k * n + (i + 1) % n, c = (k + 1) * n + (i + 1) % n, d = (k + 1) * n + i;
      m.t.emplace_back(a, b, c);
      m.t.emplace_back(a, c, d);
    }
  }
  return m;
}

// A UV sphere about the origin: `bands` latitude bands, n segments.
Mesh sphereMesh(double r, int n, int bands) {
  Mesh m;
  m.v.emplace_back(0, 0, r);
  for (int k = 1; k < bands; ++k) {
    const double th = M_PI * k / bands;
    for (int i = 0; i < n; ++i) {
      const double a = 2.0 * M_PI * i / n;
      m.v.emplace_back(r * std::sin(th) * std::cos(a), r * std::sin(th) * std::sin(a), r * std::cos(th));
    }
  }
  m.v.emplace_back(0, 0, -r);
  const int south = static_cast<int>(m.v.size()) - 1;
  auto ring = [n](int k, int i) { return 1 + (k - 1) * n + (i % n); };
  for (int i = 0; i < n; ++i) m.t.emplace_back(0, ring(1, i), ring(1, i + 1));
  for (int k = 1; k < bands - 1; ++k) {
    for (int i = 0; i < n; ++i) {
      m.t.emplace_back(ring(k, i), ring(k + 1, i), ring(k + 1, i + 1));
      m.t.emplace_back(ring(k, i), ring(k + 1, i + 1), ring(k, i + 1));
    }
  }
  for (int i = 0; i < n; ++i) m.t.emplace_back(south, ring(bands - 1, i + 1), ring(bands - 1, i));
  return m;
}

Eigen::AlignedBox3d boxAround(const Vector3d& p) { return Eigen::AlignedBox3d(p, p); }

double angle(const Vector3d& a, const Vector3d& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

// Kernel bounds over a region of points at distances dmin..dmax from p (u = 1 - s / R^2 over
// [umin, umax]): w <= umax^3, |w'(s)| <= 3 umax^2 / R^2, and the Hessian of x -> w(|p - x|^2),
// 2 w' I + 4 w'' y y^T with |y|^2 = s = R^2 (1 - u), has norm <= (6 u^2 + 24 u (1 - u)) / R^2
// = (24 u - 18 u^2) / R^2, largest (8 / R^2) at u = 2/3.
struct KernelBound {
  double w = 0.0, ws = 0.0, hess = 0.0;
};
KernelBound kernelBound(double dmin, double dmax, double R) {
  auto uOf = [R](double d) { return std::max(0.0, 1.0 - d * d / (R * R)); };
  const double umax = uOf(dmin), umin = uOf(dmax);
  const double u = std::clamp(2.0 / 3.0, umin, umax);
  KernelBound k;
  k.w = umax * umax * umax;
  k.ws = 3.0 * umax * umax / (R * R);
  k.hess = (24.0 * u - 18.0 * u * u) / (R * R);
  return k;
}

// Midpoint rule on a triangle: |error| <= (M / 2) int |x - c|^2 dA = (M / 2) A (e1^2 + e2^2 +
// e3^2) / 36. The field cuts big triangles finer, which only lowers this.
double quadratureBound(const KernelBound& k, double A, double sum_e2) { return 0.5 * k.hess * A * sum_e2 / 36.0; }

double sumEdges2(const std::vector<Vector3d>& v, const Eigen::Vector3i& t) {
  return (v[t[1]] - v[t[0]]).squaredNorm() + (v[t[2]] - v[t[1]]).squaredNorm() + (v[t[0]] - v[t[2]]).squaredNorm();
}

double longestEdge(const Mesh& m, const Eigen::Vector3i& t) {
  return std::max({(m.v[t[1]] - m.v[t[0]]).norm(), (m.v[t[2]] - m.v[t[1]]).norm(), (m.v[t[0]] - m.v[t[2]]).norm()});
}
double area(const Mesh& m, const Eigen::Vector3i& t) {
  return 0.5 * (m.v[t[1]] - m.v[t[0]]).cross(m.v[t[2]] - m.v[t[0]]).norm();
}

// The bound on |N_mesh(p) - N_true(p)| for cylinderMesh (its ends beyond reach of p). Per quad
// (a flat rectangle, mid-angle phi_m, half angle alpha = pi / n, sagitta delta = r (1 - cos alpha)),
// with the radial projection x -> x' onto the true cylinder (Jacobian dA'/dA in
// [cos alpha, 1 / cos alpha]):
//   quadrature   (M / 2) A (e1^2 + e2^2 + e3^2) / 36 per triangle;
//   positions    |w(x) - w(x')| <= |w'| delta 2 D  (D >= |p - x|, |p - x'|);
//   area         w |1 - dA'/dA| <= u^3 (1 / cos alpha - 1);
//   normals      n(x') = cos psi n_f + sin psi t: the cos part <= u^3 (1 - cos alpha); the sin
//                part is odd about the quad's mid-plane, so only w's difference between mirror
//                points counts: <= |w'| (2 r alpha) 2 D alpha / 2.
double cylinderBound(const Mesh& m, int n, double r, const Vector3d& p, double R) {
  const double alpha = M_PI / n, delta = r * (1.0 - std::cos(alpha));
  double E = 0.0;
  for (std::size_t q = 0; q + 1 < m.t.size(); q += 2) {
    const Eigen::Vector3i &t1 = m.t[q], &t2 = m.t[q + 1];
    const Vector3d c = 0.25 * (m.v[t1[0]] + m.v[t1[1]] + m.v[t1[2]] + m.v[t2[2]]);
    const double rho = 0.5 * longestEdge(m, t1);  // half the quad's diagonal
    const double dc = (p - c).norm();
    const double dmin = std::max(0.0, dc - rho - delta), D = dc + rho + delta;
    if (dmin >= R) continue;
    const KernelBound k = kernelBound(dmin, D, R);
    const double A = area(m, t1) + area(m, t2);
    E += quadratureBound(k, area(m, t1), sumEdges2(m.v, t1)) + quadratureBound(k, area(m, t2), sumEdges2(m.v, t2));
    E += k.ws * delta * 2.0 * D * A;
    E += k.w * (1.0 / std::cos(alpha) - 1.0) * A;
    E += (k.w * (1.0 - std::cos(alpha)) + k.ws * (2.0 * r * alpha) * 2.0 * D * alpha / 2.0) * A;
  }
  return E;
}

// The same for sphereMesh, per triangle and without the mirror cancellation: the normal at the
// projection x' = r x / |x| turns by at most alpha_T from the facet's (largest at a vertex: the
// angle grows with |x|), |x - x'| <= r - h_T (h_T the facet plane's distance from the centre),
// dA'/dA = r^2 h_T / |x|^3 in [h_T / r, r^2 / h_T^2].
double sphereBound(const Mesh& m, double r, const Vector3d& p, double R) {
  double E = 0.0;
  for (const Eigen::Vector3i& t : m.t) {
    const Vector3d a = m.v[t[0]], b = m.v[t[1]], c = m.v[t[2]];
    const Vector3d nf = (b - a).cross(c - a).normalized();
    const double h = nf.dot(a), delta = r - h;
    double alpha = 0.0;
    for (const Vector3d* x : {&a, &b, &c}) alpha = std::max(alpha, angle(nf, *x));
    const Vector3d cen = (a + b + c) / 3.0;
    const double rho = std::max({(a - cen).norm(), (b - cen).norm(), (c - cen).norm()});
    const double dc = (p - cen).norm();
    const double dmin = std::max(0.0, dc - rho - delta), D = dc + rho + delta;
    if (dmin >= R) continue;
    const KernelBound k = kernelBound(dmin, D, R);
    const double A = area(m, t);
    E += quadratureBound(k, A, sumEdges2(m.v, t));
    E += k.ws * delta * 2.0 * D * A;
    E += k.w * std::max(1.0 - h / r, r * r / (h * h) - 1.0) * A;
    E += k.w * alpha * A;
  }
  return E;
}

// The angle bound from |N_mesh - N_true| <= E: the true direction is within asin(E / |N_true|)
// of the mesh's, and |N_true| >= |N_mesh| - E.
double angleBound(const Vector3d& N, double E) {
  const double rest = N.norm() - E;
  return rest > 0.0 ? std::asin(std::min(1.0, E / rest)) : M_PI;
}

}  // namespace

// A 10 x 10 m square cut into irregular triangles (a fan about an off-centre point, plus slivers):
// N is the face's normal to rounding, its weight that of the kernel over the plane, and the
// derivatives vanish (n constant).
TEST(SurfaceField, FlatFaceIsExactWhateverTheTriangles) {
  Mesh m;
  const Eigen::Matrix3d R_WF = Eigen::AngleAxisd(0.7, Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Vector3d hub = R_WF * Vector3d(0.37, -1.1, 0);
  m.v.push_back(hub);
  const int K = 37;
  for (int i = 0; i < K; ++i) {
    const double a = 2.0 * M_PI * i / K;
    m.v.push_back(R_WF * Vector3d(5 * std::cos(a) * (1 + 0.1 * std::sin(3 * a)), 5 * std::sin(a), 0));
  }
  for (int i = 0; i < K; ++i) m.t.emplace_back(0, 1 + i, 1 + (i + 1) % K);
  const double R = 0.9;
  const SurfaceField f(m.v, m.t, R, boxAround(hub));
  const Vector3d n = R_WF.col(2);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int k = 0; k < 200; ++k) {
    const double d = 0.05 + 0.6 * (U(rng) + 1.0) / 2.0;  // within 0.83 R (the load check)
    const Vector3d p = hub + R_WF * Vector3d(U(rng), U(rng), 0) + d * n;
    const SurfaceField::Sample s = f.sample(p, R_WF * Vector3d(U(rng), U(rng), 0), R_WF * Vector3d(U(rng), U(rng), 0));
    ASSERT_GT(s.weight, 0.0);
    EXPECT_LT(angle(s.N, n), 1e-12);
    EXPECT_NEAR(s.N.norm(), s.weight, 1e-12 * s.weight);
    // The plane's weight, pi R^2 (1 - d^2/R^2)^4 / 4, by the midpoint rule (bound as above).
    const double u = 1.0 - d * d / (R * R);
    const double exact = M_PI * R * R * std::pow(u, 4) / 4.0;
    double q = 0.0;  // the sub-triangles of each triangle (edges / m, m = ceil(longest / (R / 8)))
    for (const auto& t : m.t) {
      const double mm = std::ceil(longestEdge(m, t) / (R / 8));
      q += quadratureBound(kernelBound(0.0, 2 * R, R), area(m, t), sumEdges2(m.v, t) / (mm * mm));
    }
    EXPECT_NEAR(s.weight, exact, q);
    EXPECT_LT(s.dN.cross(n).norm(), 1e-12 * s.weight);  // n constant: N' and N'' along n
    EXPECT_LT(s.ddN.cross(n).norm(), 1e-12 * s.weight);
  }
}

namespace {

// The quadrature points of SurfaceField's rule (surface_field.hpp: m = ceil(longest edge / (R / 8)),
// m^2 sub-triangles, centroid and area), rebuilt here for the derivative test's bound.
struct QPoint {
  Vector3d x;
  double a;
};
std::vector<QPoint> quadraturePoints(const Mesh& mesh, double R) {
  std::vector<QPoint> q;
  for (const auto& t : mesh.t) {
    const Vector3d a = mesh.v[t[0]], b = mesh.v[t[1]], c = mesh.v[t[2]];
    const int m = std::max(1, static_cast<int>(std::ceil(longestEdge(mesh, t) / (R / 8.0))));
    const Vector3d eu = (b - a) / m, ev = (c - a) / m;
    const double sub = area(mesh, t) / (double(m) * m);
    for (int i = 0; i < m; ++i)
      for (int j = 0; i + j < m; ++j) {
        q.push_back({a + (i + 1.0 / 3) * eu + (j + 1.0 / 3) * ev, sub});
        if (i + j <= m - 2) q.push_back({a + (i + 2.0 / 3) * eu + (j + 2.0 / 3) * ev, sub});
      }
  }
  return q;
}

}  // namespace

// N' and N'' are the time derivatives of N along p(t), checked by central differences
// (f(t + h) - f(t - h)) / 2h of N and of N' with h = 1e-4 s. Their truncation error is
// h^2 / 6 sup |f'''|, and f''' = sum a n d^k w / dt^k (k = 3 for N, 4 for N') with, from
// s = y.y (|y| <= R where w != 0), s' = 2 y.v, s'' = 2 (v.v + y.a), s''' = 2 (3 v.a + y.j),
// s'''' = 2 (3 a.a + 4 v.j + y.snap) and w' = -3 u^2 / R^2, w'' = 6 u / R^4, w''' = -6 / R^6:
//   |d3w/dt3| <= |w'''| |s'|^3 + 3 |w''| |s'| |s''| + |w'| |s'''|,
//   |d4w/dt4| <= 6 |w'''| |s'|^2 |s''| + |w''| (3 |s''|^2 + 4 |s'| |s'''|) + |w'| |s''''|,
// summed over the area within reach (the points within R, rebuilt here); plus rounding
// 1e-15 |f| / h; and for N' a kink: w''' jumps where a point crosses the ball's boundary, so N'''
// jumps by a |w'''| |s'|^3 per crossing, which shifts the central difference by at most h / 2 of
// the jump; the points that can cross within +-h are those within h |v| of the boundary.
TEST(SurfaceField, TimeDerivativesAreThoseAlongTheMotion) {
  const Mesh mesh = cylinderMesh(1.5, 96, 2.0, 0.1, 60);
  const double R = 0.8;
  const SurfaceField f(mesh.v, mesh.t, R, Eigen::AlignedBox3d(Vector3d(-3, -3, 2), Vector3d(3, 3, 8)));
  const std::vector<QPoint> pts = quadraturePoints(mesh, R);
  ASSERT_EQ(pts.size(), f.points());
  // p(t) at 0.35-0.45 m from the wall, round it and up and down.
  auto path = [](double t, Vector3d& p, Vector3d& v, Vector3d& a) {
    const double r = 1.9 + 0.05 * std::sin(3 * t), ph = 0.8 * t, z = 5 + 0.3 * std::sin(t);
    const double dr = 0.15 * std::cos(3 * t), ddr = -0.45 * std::sin(3 * t);
    p = Vector3d(r * std::cos(ph), r * std::sin(ph), z);
    v = Vector3d(dr * std::cos(ph) - 0.8 * r * std::sin(ph), dr * std::sin(ph) + 0.8 * r * std::cos(ph), 0.3 * std::cos(t));
    a = Vector3d(ddr * std::cos(ph) - 1.6 * dr * std::sin(ph) - 0.64 * r * std::cos(ph),
                 ddr * std::sin(ph) + 1.6 * dr * std::cos(ph) - 0.64 * r * std::sin(ph), -0.3 * std::sin(t));
  };
  auto at = [&](double t) {
    Vector3d p, v, a;
    path(t, p, v, a);
    return f.sample(p, v, a);
  };
  // Bounds of the path's derivatives (each term of x, y bounded by its amplitude, times sqrt 2
  // for the two components, plus z's): |v| < 1.7, |a| < 2.5, |j| < 6, |snap| < 15.
  const double v = 1.7, ac = 2.5, j = 6.0, sn = 15.0;
  const double s1 = 2 * R * v, s2 = 2 * (v * v + R * ac), s3 = 2 * (3 * v * ac + R * j), s4 = 2 * (3 * ac * ac + 4 * v * j + R * sn);
  const double w1 = 3 / (R * R), w2 = 6 / std::pow(R, 4), w3 = 6 / std::pow(R, 6);
  const double d3w = w3 * s1 * s1 * s1 + 3 * w2 * s1 * s2 + w1 * s3;
  const double d4w = 6 * w3 * s1 * s1 * s2 + w2 * (3 * s2 * s2 + 4 * s1 * s3) + w1 * s4;
  const double h = 1e-4;
  for (double t = 0.0; t < 6.0; t += 0.37) {
    const auto s = at(t), sp = at(t + h), sm = at(t - h);
    Vector3d p, vv, a;
    path(t, p, vv, a);
    double reach_area = 0.0, kink = 0.0;
    for (const QPoint& q : pts) {
      const double d = (p - q.x).norm();
      if (d < R + h * v) reach_area += q.a;
      if (std::abs(d - R) <= h * v) kink += q.a * w3 * s1 * s1 * s1;
    }
    const double e1 = ((sp.N - sm.N) / (2 * h) - s.dN).norm(), e2 = ((sp.dN - sm.dN) / (2 * h) - s.ddN).norm();
    EXPECT_LT(e1, h * h / 6 * reach_area * d3w + 1e-15 * s.N.norm() / h) << "t " << t;
    EXPECT_LT(e2, h * h / 6 * reach_area * d4w + 1e-15 * s.dN.norm() / h + h / 2 * kink) << "t " << t;
    EXPECT_GT(s.dN.norm(), 0.0);
    // The differences are errors of the differencing, not of the derivatives: far below them.
    EXPECT_LT(e1, 1e-4 * s.dN.norm());
    EXPECT_LT(e2, 1e-3 * s.ddN.norm());
  }
}

// A 512-segment cylinder (r = 1.5 m, rings a chord apart, ends beyond reach) at 100 random points
// 0.3-0.6 m off the wall: the inward direction -N / |N| is within the tessellation bound of the
// analytic inward normal (the radial direction normal to the axis).
TEST(SurfaceField, MeshCylinderMatchesTheAnalyticNormalWithinItsTessellationBound) {
  const int n = 512;
  const double r = 1.5, chord = 2 * r * std::sin(M_PI / n), R = 0.8;
  const int rings = static_cast<int>(std::ceil(3.6 / chord));
  const Mesh m = cylinderMesh(r, n, 3.2, 3.6 / rings, rings);
  const SurfaceField f(m.v, m.t, R, Eigen::AlignedBox3d(Vector3d(-3, -3, 4), Vector3d(3, 3, 6)));
  std::mt19937 rng(22);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  double worst = 0.0, worst_bound = 0.0, tightest = 1.0;
  for (int k = 0; k < 100; ++k) {
    const double ph = 2 * M_PI * U(rng), z = 4.0 + 2.0 * U(rng), rp = r + 0.3 + 0.3 * U(rng);
    const Vector3d p(rp * std::cos(ph), rp * std::sin(ph), z);
    const SurfaceField::Sample s = f.sample(p, Vector3d::Zero(), Vector3d::Zero());
    const Vector3d analytic = -Vector3d(p.x(), p.y(), 0).normalized();
    const double err = angle(-s.N, analytic), bound = angleBound(s.N, cylinderBound(m, n, r, p, R));
    EXPECT_LE(err, bound) << "p " << p.transpose();
    worst = std::max(worst, err);
    worst_bound = std::max(worst_bound, bound);
    tightest = std::min(tightest, bound);
  }
  // The bound is below the chord angle 2 pi / n = 0.0123 rad.
  EXPECT_LT(worst_bound, 2 * M_PI / n);
  std::printf("cylinder n = %d: worst angle %.3g rad, bounds %.3g..%.3g rad (chord angle %.3g)\n", n, worst, tightest,
              worst_bound, 2 * M_PI / n);
}

// A UV sphere (r = 1.5 m, 288 segments, 144 bands) at 300 random points 0.3-0.6 m outside: within
// its (first-order) tessellation bound of the analytic inward normal (towards the centre).
TEST(SurfaceField, MeshSphereMatchesTheAnalyticNormalWithinItsTessellationBound) {
  const double r = 1.5, R = 0.8;
  const Mesh m = sphereMesh(r, 288, 144);
  const SurfaceField f(m.v, m.t, R, Eigen::AlignedBox3d(Vector3d(-2.1, -2.1, -2.1), Vector3d(2.1, 2.1, 2.1)));
  std::mt19937 rng(23);
  std::normal_distribution<double> G(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  double worst = 0.0, worst_bound = 0.0;
  for (int k = 0; k < 300; ++k) {
    const Vector3d dir = Vector3d(G(rng), G(rng), G(rng)).normalized();
    const Vector3d p = (r + 0.3 + 0.3 * U(rng)) * dir;
    const SurfaceField::Sample s = f.sample(p, Vector3d::Zero(), Vector3d::Zero());
    const double err = angle(-s.N, -dir), bound = angleBound(s.N, sphereBound(m, r, p, R));
    EXPECT_LE(err, bound) << "p " << p.transpose();
    worst = std::max(worst, err);
    worst_bound = std::max(worst_bound, bound);
  }
  EXPECT_LT(worst_bound, 0.1);  // a bound that says something: under 6 degrees
  std::printf("sphere: worst angle %.3g rad, bound up to %.3g rad\n", worst, worst_bound);
}

namespace {

// The water tower's first 12 s (approach, touch, press at 5 N, up the wall from z = 5 to 7 m)
// against a 256-segment mesh tank: surface_normal on the analytic cylinder or on the mesh.
std::string towerStart(const std::string& obj, const std::string& surface) {
  std::ifstream in(std::string(MORPHEUS_SOURCE_DIR) + "/scenarios/water_tower.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  text = text.substr(0, text.find("    # 12-22 s over the dome"));
  text = std::regex_replace(text, std::regex("duration: 47.0"), "duration: 12.0");
  text = std::regex_replace(text, std::regex("file: vehicles/"),
                            "file: " + std::string(MORPHEUS_SOURCE_DIR) + "/scenarios/vehicles/");
  text = std::regex_replace(text, std::regex(R"(surface: \{type: cylinder, centre: \[0, 0, 0\], axis: \[0, 0, 1\], radius: 1.5\})"),
                            "surface: " + surface);
  return text + "integrator:\n  method: arkode_erk\nworld:\n  meshes:\n    - {file: " + obj +
         ", name: tank}\noutput:\n  log_rate: 100\n";
}

std::vector<std::vector<double>> readCsv(const fs::path& p, std::vector<std::string>& head) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  std::stringstream hs(line);
  std::string cell;
  head.clear();
  while (std::getline(hs, cell, ',')) head.push_back(cell);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::vector<double> row;
    while (std::getline(ls, cell, ',')) row.push_back(std::atof(cell.c_str()));
    rows.push_back(row);
  }
  return rows;
}

void writeObj(const Mesh& m, const fs::path& p) {
  std::ofstream o(p);
  o.precision(17);
  for (const Vector3d& v : m.v) o << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
  for (const auto& t : m.t) o << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
}

}  // namespace

// The flight on the mesh tank matches the flight on the analytic cylinder. Bound: eps = the
// largest normal bound (as above) along the path (its azimuth, r 1.96-2.0 m, z 5-7 m). The
// reference frames lock the tool on directions eps apart and keep z_B nearest to z_W, 90 degrees
// from them, so the references differ by <= 2 eps; the geometric attitude loop (kR 16, kw 1.5)
// is given twice that, 4 eps, for the vehicles; the tip (0.45 m from the centre) then moves
// <= 0.45 x 4 eps; and the 5 N pressing force turns by as much, changing the normal force by
// <= 5 N x 4 eps.
TEST(SurfaceField, FlightOnAMeshTankMatchesTheAnalyticCylinder) {
  TempDir tmp;
  const int n = 256;
  const double r = 1.5, chord = 2 * r * std::sin(M_PI / n), R = 0.8;
  const int rings = static_cast<int>(std::ceil(5.0 / chord));
  const Mesh m = cylinderMesh(r, n, 3.5, 5.0 / rings, rings);
  const fs::path obj = tmp.path() / "tank.obj";
  writeObj(m, obj);
  double eps = 0.0;
  const Vector3d dir = Vector3d(-1.697409791417, -0.98, 0).normalized();
  for (double rp : {1.96, 1.98, 2.0}) {
    for (double z = 5.0; z <= 7.0001; z += 0.25) {
      const Vector3d p = rp * dir + Vector3d(0, 0, z);
      const SurfaceField f(m.v, m.t, R, boxAround(p));
      eps = std::max(eps, angleBound(f.sample(p, Vector3d::Zero(), Vector3d::Zero()).N, cylinderBound(m, n, r, p, R)));
    }
  }
  std::vector<std::vector<double>> runs[2];
  std::vector<std::string> head;
  const char* surfaces[2] = {"{type: cylinder, centre: [0, 0, 0], axis: [0, 0, 1], radius: 1.5}",
                             "{type: mesh, object: tank, reach: 0.8}"};
  for (int k = 0; k < 2; ++k) {
    const fs::path yaml = tmp.path() / (k ? "mesh.yaml" : "analytic.yaml");
    std::ofstream(yaml) << towerStart(obj.string(), surfaces[k]);
    const fs::path out = tmp.path() / (k ? "out_mesh" : "out_analytic");
    const CliResult res = runCommand(MORPHEUS_SIM_EXE, {yaml.string(), "--quiet", "--out", out.string()}, tmp);
    ASSERT_EQ(res.code, 0) << res.output;
    runs[k] = readCsv(out / "trajectory.csv", head);
  }
  ASSERT_EQ(runs[0].size(), runs[1].size());
  ASSERT_GT(runs[0].size(), 1000u);
  auto col = [&](const std::string& name) { return static_cast<std::size_t>(std::find(head.begin(), head.end(), name) - head.begin()); };
  auto quat = [&](const std::vector<double>& row, const std::string& suffix) {
    return Eigen::Quaterniond(row[col("qw" + suffix)], row[col("qx" + suffix)], row[col("qy" + suffix)], row[col("qz" + suffix)]);
  };
  double ref = 0.0, att = 0.0, pos = 0.0, fn = 0.0;
  for (std::size_t i = 0; i < runs[0].size(); ++i) {
    const auto &a = runs[0][i], &b = runs[1][i];
    ref = std::max(ref, quat(a, "_d").angularDistance(quat(b, "_d")));
    att = std::max(att, quat(a, "").angularDistance(quat(b, "")));
    pos = std::max(pos, (Vector3d(a[col("px")], a[col("py")], a[col("pz")]) - Vector3d(b[col("px")], b[col("py")], b[col("pz")])).norm());
    fn = std::max(fn, std::abs(a[col("fc_n")] - b[col("fc_n")]));
  }
  EXPECT_LE(ref, 2 * eps);
  EXPECT_LE(att, 4 * eps);
  EXPECT_LE(pos, 0.45 * 4 * eps);
  EXPECT_LE(fn, 5.0 * 4 * eps);
  std::printf("eps %.3g rad; differences: reference %.3g rad, attitude %.3g rad, position %.3g m, normal force %.3g N\n",
              eps, ref, att, pos, fn);
}

// Bad mesh surfaces: exit 2 and a message naming the key and what is wrong.
TEST(SurfaceField, BadMeshSurfacesAreRefusedAtLoad) {
  TempDir tmp;
  const fs::path obj = tmp.path() / "tank.obj";
  writeObj(cylinderMesh(1.5, 64, 3.5, 0.15, 34), obj);
  struct Case {
    std::string surface, expect;
  };
  const Case cases[] = {
      {"{type: mesh, object: silo, reach: 0.8}", "no world mesh named 'silo'"},
      {"{type: mesh, object: tank, reach: 0.3}", "too little of the mesh is within reach"},
      {"{type: mesh, object: tank, reach: -1}", "reach"},
      {"{type: mesh, object: tank}", "reach"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.surface);
    const fs::path yaml = tmp.path() / "bad.yaml";
    std::ofstream(yaml) << towerStart(obj.string(), c.surface);
    const CliResult res = runCommand(MORPHEUS_SIM_EXE, {"validate", yaml.string()}, tmp);
    EXPECT_EQ(res.code, 2) << res.output;
    EXPECT_TRUE(contains(res.output, c.expect)) << res.output;
    EXPECT_TRUE(contains(res.output, "surface")) << res.output;
  }
  // The tank's winding reversed (normals inward): the path is behind the surface.
  Mesh inverted = cylinderMesh(1.5, 64, 3.5, 0.15, 34);
  for (auto& t : inverted.t) std::swap(t[1], t[2]);
  writeObj(inverted, obj);
  const fs::path yaml = tmp.path() / "inverted.yaml";
  std::ofstream(yaml) << towerStart(obj.string(), "{type: mesh, object: tank, reach: 0.8}");
  const CliResult res = runCommand(MORPHEUS_SIM_EXE, {"validate", yaml.string()}, tmp);
  EXPECT_EQ(res.code, 2) << res.output;
  EXPECT_TRUE(contains(res.output, "behind the mesh's surface")) << res.output;
}
}  // namespace test_surface_field
