#include "radio_models/link_state.h"

#include <algorithm>
#include <cmath>

namespace autocast::radio {

LinkGeometry link_geometry_from(const LineOfSight& los) {
  switch (los.obstruction) {
    case LinkObstruction::kClear: return {LinkState::kLos, 0.0};
    case LinkObstruction::kVehicle: return {LinkState::kNlosv, los.blocker_height_m};
    case LinkObstruction::kBuilding: return {LinkState::kNlos, 0.0};
  }
  return {};
}

LinkGeometry query_link_geometry(const LineOfSightQuery& q, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return link_geometry_from(q.query(a, b));
}

namespace {
double clamp01(double x) { return std::min(1.0, std::max(0.0, x)); }
}  // namespace

StateProbabilities tr37885_state_probabilities(LosEnvironment env, VehicleDensity density, double d) {
  StateProbabilities p;
  if (env == LosEnvironment::kHighway) {
    // Highway: P = min(1, max(0, a d^2 + b d + c)) for LOS and NLOS; NLOSv is the rest.
    struct Quad { double a, b, c; };
    static constexpr Quad kLos[] = {{1.5e-6, -0.0015, 1.0}, {2.7e-6, -0.0025, 1.0}, {3.2e-6, -0.0030, 1.0}};
    static constexpr Quad kNlos[] = {{-2.9e-7, 0.00059, 0.0017}, {-3.7e-7, 0.00061, 0.015}, {-4.1e-7, 0.00067, 0.0}};
    const auto& l = kLos[static_cast<int>(density)];
    const auto& n = kNlos[static_cast<int>(density)];
    // The quadratics turn around at their vertex (-b / 2a: ~463 m for medium density LOS), after which
    // P_LOS would grow again with distance. We hold each at its vertex value beyond it (our guard for
    // an extrapolated fit; ns-3 evaluates the raw quadratic).
    const double dl = std::min(d, -l.b / (2.0 * l.a));
    const double dn = std::min(d, -n.b / (2.0 * n.a));
    p.los = clamp01(l.a * dl * dl + l.b * dl + l.c);
    p.nlos = std::min(clamp01(n.a * dn * dn + n.b * dn + n.c), 1.0 - p.los);
    p.nlosv = 1.0 - p.los - p.nlos;
  } else {
    // Urban: P_LOS = A exp(-B d); P_NLOSv = 1/(a d) exp(-(ln d - m)^2 / s); NLOS is the rest.
    struct Urb { double A, B, a, m, s; };
    static constexpr Urb kU[] = {{0.8548, 0.0064, 0.0396, 5.2718, 3.4827},
                                 {0.8372, 0.0114, 0.0312, 5.0063, 2.4544},
                                 {0.8962, 0.0170, 0.0242, 5.0115, 2.2092}};
    const auto& u = kU[static_cast<int>(density)];
    const double dd = std::max(d, 1e-3);
    p.los = clamp01(u.A * std::exp(-u.B * dd));
    const double lnd = std::log(dd);
    p.nlosv = std::min(clamp01(1.0 / (u.a * dd) * std::exp(-(lnd - u.m) * (lnd - u.m) / u.s)), 1.0 - p.los);
    p.nlos = 1.0 - p.los - p.nlosv;
  }
  return p;
}

LinkState state_from_uniform(const StateProbabilities& p, double u) {
  if (u < p.los) return LinkState::kLos;
  if (u < p.los + p.nlosv) return LinkState::kNlosv;
  return LinkState::kNlos;
}

}  // namespace autocast::radio
