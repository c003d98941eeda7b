#include "observables/profiles.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include "observables/binning.hpp"

namespace granshear::observables {

namespace {

void init(Profile& p, int axis, int bins) {
  p.axis = axis;
  for (auto* v : {&p.center, &p.count, &p.density, &p.ux_lab, &p.ux, &p.uy, &p.uz, &p.T}) {
    v->assign(static_cast<std::size_t>(bins), 0.0);
  }
}

void reset(Profile& p) {
  for (auto* v : {&p.count, &p.density, &p.ux_lab, &p.ux, &p.uy, &p.uz, &p.T}) {
    std::fill(v->begin(), v->end(), 0.0);
  }
}

}  // namespace

Profiles::Profiles(int bins, int dimension) : dimension_(dimension) {
  if (bins < 1) throw std::invalid_argument("profile_bins must be >= 1");
  if (dimension != 2 && dimension != 3) {
    throw std::invalid_argument("profiles: dimension must be 2 or 3");
  }
  init(y_, 1, bins);
  init(z_, 2, bins);
  sq_y_.assign(static_cast<std::size_t>(bins), 0.0);
  sq_z_.assign(static_cast<std::size_t>(bins), 0.0);
  mass_y_.assign(static_cast<std::size_t>(bins), 0.0);
  mass_z_.assign(static_cast<std::size_t>(bins), 0.0);
}

void Profiles::measure(const Snapshot& s) {
  measure(one_piece(s));
}

void Profiles::measure(const SnapshotPieces& each) {
  const int nb = static_cast<int>(y_.bins());
  double L = 0;
  reset(y_);
  reset(z_);
  std::fill(sq_y_.begin(), sq_y_.end(), 0.0);
  std::fill(sq_z_.begin(), sq_z_.end(), 0.0);
  // Mixtures (Snapshot::mass given): mass-weighted velocities (momentum / mass per bin) and T.
  bool weighted = false;
  bool first = true;
  each([&](const Snapshot& s) {
    L = s.L;
    weighted = !s.mass.empty();
    if (weighted && first) {
      std::fill(mass_y_.begin(), mass_y_.end(), 0.0);
      std::fill(mass_z_.begin(), mass_z_.end(), 0.0);
    }
    first = false;
    for (std::size_t i = 0; i < s.size(); ++i) {
      const Vec3 V = s.peculiar(i);
      for (Profile* p : {&y_, &z_}) {
        const auto b = static_cast<std::size_t>(detail::bin_index(s.r[i][p->axis], L, nb));
        p->count[b] += 1;
        if (weighted) {
          const double m = s.mass[i];
          p->ux_lab[b] += m * s.v[i].x;
          p->ux[b] += m * V.x;
          p->uy[b] += m * V.y;
          p->uz[b] += m * V.z;
          (p == &y_ ? mass_y_ : mass_z_)[b] += m;
        } else {
          p->ux_lab[b] += s.v[i].x;
          p->ux[b] += V.x;
          p->uy[b] += V.y;
          p->uz[b] += V.z;
        }
      }
    }
  });
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double slab = (dimension_ == 2 ? L * L : L * L * L) / nb;
  const double dof = dimension_ == 2 ? 2.0 : 3.0;
  for (Profile* p : {&y_, &z_}) {
    p->L = L;
    for (int b = 0; b < nb; ++b) {
      const auto ub = static_cast<std::size_t>(b);
      p->center[ub] = -0.5 * L + (b + 0.5) * L / nb;
      const double c = p->count[ub];
      p->density[ub] = c / slab;
      if (c > 0 && weighted) {
        const double mb = (p == &y_ ? mass_y_ : mass_z_)[ub];
        p->ux_lab[ub] /= mb;
        p->ux[ub] /= mb;
        p->uy[ub] /= mb;
        p->uz[ub] /= mb;
      } else if (c > 0) {
        p->ux_lab[ub] /= c;
        p->ux[ub] /= c;
        p->uy[ub] /= c;
        p->uz[ub] /= c;
      } else {
        p->ux_lab[ub] = p->ux[ub] = p->uy[ub] = p->uz[ub] = nan;
      }
    }
  }
  each([&](const Snapshot& s) {
    for (std::size_t i = 0; i < s.size(); ++i) {
      const Vec3 V = s.peculiar(i);
      const auto by = static_cast<std::size_t>(detail::bin_index(s.r[i].y, L, nb));
      const auto bz = static_cast<std::size_t>(detail::bin_index(s.r[i].z, L, nb));
      const double m = weighted ? s.mass[i] : 1.0;
      if (weighted) {
        sq_y_[by] += m * norm2(V - Vec3{y_.ux[by], y_.uy[by], y_.uz[by]});
        sq_z_[bz] += m * norm2(V - Vec3{z_.ux[bz], z_.uy[bz], z_.uz[bz]});
      } else {
        sq_y_[by] += norm2(V - Vec3{y_.ux[by], y_.uy[by], y_.uz[by]});
        sq_z_[bz] += norm2(V - Vec3{z_.ux[bz], z_.uy[bz], z_.uz[bz]});
      }
    }
  });
  for (int b = 0; b < nb; ++b) {
    const auto ub = static_cast<std::size_t>(b);
    y_.T[ub] = y_.count[ub] >= 2 ? sq_y_[ub] / (dof * (y_.count[ub] - 1)) : nan;
    z_.T[ub] = z_.count[ub] >= 2 ? sq_z_[ub] / (dof * (z_.count[ub] - 1)) : nan;
  }
}

}  // namespace granshear::observables
