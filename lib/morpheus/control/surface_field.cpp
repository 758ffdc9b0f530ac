#include "morpheus/control/surface_field.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace morpheus {

namespace {

constexpr double kSubPerReach = 8.0;                // sub-triangle edges <= R / 8
constexpr std::size_t kMaxPoints = 4'000'000;       // quadrature points of one field
constexpr double kMaxCells = double(1LL << 21) - 3.0;  // per axis

}  // namespace

std::uint64_t SurfaceField::cellKey(long long ix, long long iy, long long iz) const {
  return std::uint64_t(ix) | (std::uint64_t(iy) << kBits) | (std::uint64_t(iz) << (2 * kBits));
}

void SurfaceField::addTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d cr = (b - a).cross(c - a);
  const double area = 0.5 * cr.norm();
  if (!(area > 0.0)) return;
  const Eigen::Vector3d n = cr.normalized();
  const double edge = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
  const int m = std::max(1, static_cast<int>(std::ceil(edge / (R_ / kSubPerReach))));
  if (x_.size() + std::size_t(m) * std::size_t(m) > kMaxPoints) {
    throw std::invalid_argument("the mesh near the path needs more than " + std::to_string(kMaxPoints) +
                                " quadrature points at this reach (sub-triangles of reach / 8): raise `reach`");
  }
  sub_edge_ = std::max(sub_edge_, edge / m);
  const Eigen::Vector3d eu = (b - a) / m, ev = (c - a) / m;
  const double sub_area = area / (double(m) * m);
  // Upward sub-triangles (i, j), i + j <= m - 1: centroid a + (i + 1/3) eu + (j + 1/3) ev;
  // downward ones, i + j <= m - 2: a + (i + 2/3) eu + (j + 2/3) ev.
  for (int i = 0; i < m; ++i) {
    for (int j = 0; i + j < m; ++j) {
      x_.emplace_back(a + (i + 1.0 / 3.0) * eu + (j + 1.0 / 3.0) * ev);
      if (i + j <= m - 2) x_.emplace_back(a + (i + 2.0 / 3.0) * eu + (j + 2.0 / 3.0) * ev);
    }
  }
  const std::size_t added = std::size_t(m) * std::size_t(m);
  n_.insert(n_.end(), added, n);
  a_.insert(a_.end(), added, sub_area);
}

SurfaceField::SurfaceField(const std::vector<Eigen::Vector3d>& vertices_W, const std::vector<Eigen::Vector3i>& triangles,
                           double reach, const Eigen::AlignedBox3d& region)
    : R_(reach) {
  if (!(reach > 0.0) || !std::isfinite(reach)) throw std::invalid_argument("reach must be a positive number of metres");
  Eigen::AlignedBox3d near = region;
  near.min().array() -= reach;
  near.max().array() += reach;
  for (const Eigen::Vector3i& t : triangles) {
    const Eigen::Vector3d &a = vertices_W[t[0]], &b = vertices_W[t[1]], &c = vertices_W[t[2]];
    Eigen::AlignedBox3d box(a);
    box.extend(b).extend(c);
    if (box.intersects(near)) addTriangle(a, b, c);
  }
  // The grid: cells of size R from one cell below the points' lowest corner.
  Eigen::AlignedBox3d bounds;
  for (const Eigen::Vector3d& x : x_) bounds.extend(x);
  if (x_.empty()) return;
  origin_ = bounds.min().array() - R_;
  if (((bounds.max() - origin_) / R_).maxCoeff() > kMaxCells) {
    throw std::invalid_argument("the mesh near the path spans more than 2 million reaches: raise `reach`");
  }
  std::vector<std::uint64_t> keys(x_.size());
  for (std::size_t i = 0; i < x_.size(); ++i) {
    const Eigen::Vector3d c = ((x_[i] - origin_) / R_).array().floor();
    keys[i] = cellKey(static_cast<long long>(c.x()), static_cast<long long>(c.y()), static_cast<long long>(c.z()));
  }
  std::vector<std::size_t> order(x_.size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) { return keys[i] < keys[j]; });
  auto permute = [&](auto& v) {
    auto copy = v;
    for (std::size_t k = 0; k < order.size(); ++k) v[k] = copy[order[k]];
  };
  permute(x_);
  permute(n_);
  permute(a_);
  keys_.resize(keys.size());
  for (std::size_t k = 0; k < order.size(); ++k) keys_[k] = keys[order[k]];
}

void SurfaceField::accumulate(std::size_t i, const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                              const Eigen::Vector3d& acc, Sample& s) const {
  const Eigen::Vector3d y = p - x_[i];
  const double R2 = R_ * R_;
  const double q = y.squaredNorm() / R2;
  if (q >= 1.0) return;
  const double u = 1.0 - q;
  const double w = u * u * u, ws = -3.0 * u * u / R2, wss = 6.0 * u / (R2 * R2);
  const double s1 = 2.0 * y.dot(v), s2 = 2.0 * (v.squaredNorm() + y.dot(acc));
  const double aw = a_[i] * w;
  s.N += aw * n_[i];
  s.dN += (a_[i] * ws * s1) * n_[i];
  s.ddN += (a_[i] * (wss * s1 * s1 + ws * s2)) * n_[i];
  s.weight += aw;
  s.facing += aw * y.dot(n_[i]);
}

SurfaceField::Sample SurfaceField::sample(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                                          const Eigen::Vector3d& a) const {
  Sample s;
  if (keys_.empty()) return s;
  const Eigen::Vector3d c = ((p - origin_) / R_).array().floor();
  if (!(c.array().abs() < 1e15).all()) return s;
  const long long cx = static_cast<long long>(c.x()), cy = static_cast<long long>(c.y()),
                  cz = static_cast<long long>(c.z());
  const long long top = (1LL << kBits) - 1;
  const long long x0 = std::max(0LL, cx - 1), x1 = std::min(top, cx + 1);
  if (x0 > x1) return s;
  for (long long iz = cz - 1; iz <= cz + 1; ++iz) {
    if (iz < 0 || iz > top) continue;
    for (long long iy = cy - 1; iy <= cy + 1; ++iy) {
      if (iy < 0 || iy > top) continue;
      // Cells (x0..x1, iy, iz) are consecutive keys: one run of points.
      auto lo = std::lower_bound(keys_.begin(), keys_.end(), cellKey(x0, iy, iz));
      auto hi = std::upper_bound(lo, keys_.end(), cellKey(x1, iy, iz));
      for (auto it = lo; it != hi; ++it) accumulate(static_cast<std::size_t>(it - keys_.begin()), p, v, a, s);
    }
  }
  return s;
}

}  // namespace morpheus
