// The fatigue models themselves (see fatigue.hpp for the equations and the sources): the
// model choice, Ma et al. 2009 (closed forms, endurance, an RK4 check), the three-compartment
// model (closed-form endurance, derivative, RK4 step), the remaining-force fraction and
// simulate_fatigue over a load history. The per-group parameters these run with are in
// fatigue_calibration.cpp, a constant hold and its output in fatigue_hold.cpp.
#include "manikin/fatigue.hpp"
#include "manikin/text.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace manikin {

// ---- model choice -----------------------------------------------------------------------

FatigueModel fatigue_model_from_string(const std::string& name) {
  const std::string n = lowercase(name);
  if (n == "ma") return FatigueModel::ma;
  if (n == "3cc" || n == "three-compartment" || n == "three_compartment")
    return FatigueModel::three_compartment;
  throw InputError("unknown fatigue model '" + name + "' (expected ma or 3cc)");
}

const char* fatigue_model_name(FatigueModel model) {
  return model == FatigueModel::ma ? "ma" : "3cc";
}

// ---- Ma ---------------------------------------------------------------------------------

double ma_endurance_time(double f, double k) {
  if (f <= 0) return kInfinity;
  if (f >= 1) return 0.0;
  return -std::log(f) / (k * f);
}

double ma_capacity(double f, double k, double t) { return std::exp(-k * f * t); }

double ma_recovery(double c0, double R, double t) { return 1.0 - (1.0 - c0) * std::exp(-R * t); }

double ma_endurance_rk4(double f, double k, double dt) {
  if (f <= 0) return kInfinity;
  if (f >= 1) return 0.0;
  auto rhs = [&](double F) { return -k * f * F; };
  double F = 1.0, t = 0.0;
  for (;;) {
    const double k1 = rhs(F), k2 = rhs(F + 0.5 * dt * k1), k3 = rhs(F + 0.5 * dt * k2),
                 k4 = rhs(F + dt * k3);
    const double Fn = F + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
    if (Fn <= f) {
      // Cubic Hermite on [t, t + dt] with the end slopes from the ODE; bisection for F = f.
      const double d0 = rhs(F) * dt, d1 = rhs(Fn) * dt;
      auto H = [&](double s) {
        const double s2 = s * s, s3 = s2 * s;
        return (2 * s3 - 3 * s2 + 1) * F + (s3 - 2 * s2 + s) * d0 + (-2 * s3 + 3 * s2) * Fn +
               (s3 - s2) * d1;
      };
      double lo = 0, hi = 1;
      for (int i = 0; i < 100; ++i) {
        const double mid = 0.5 * (lo + hi);
        (H(mid) > f ? lo : hi) = mid;
      }
      return t + 0.5 * (lo + hi) * dt;
    }
    F = Fn;
    t += dt;
  }
}

// ---- three-compartment model ------------------------------------------------------------

double three_compartment_endurance_time(double f, double F, double R) {
  if (f <= 0) return kInfinity;
  if (f >= 1) return 0.0;
  const double a = R * (1.0 - f) / (F * f);
  if (a >= 1.0) return kInfinity;
  return -std::log(1.0 - a) / R;
}

double three_compartment_steady_fatigue(double f, double F, double R) { return F * f / R; }

void three_compartment_derivative(const ThreeCompartmentState& s, double target, bool rest,
                                  const ThreeCompartmentParams& p, double d[3]) {
  double C;
  if (s.active < target)
    C = s.resting > target - s.active ? p.LD * (target - s.active) : p.LD * s.resting;
  else
    C = p.LR * (target - s.active);
  const double R = rest ? p.r * p.R : p.R;
  d[0] = C - p.F * s.active;
  d[1] = p.F * s.active - R * s.fatigued;
  d[2] = -C + R * s.fatigued;
}

namespace {

// One RK4 step where the target (and with it the rest flag) may vary within the step.
template <class Target>
void rk4_3cc(ThreeCompartmentState& s, const ThreeCompartmentParams& p, double rest_fraction,
             double h, Target target_at /* s in [0, h] -> target */) {
  auto eval = [&](const ThreeCompartmentState& x, double tau, double d[3]) {
    const double tl = target_at(tau);
    three_compartment_derivative(x, tl, tl <= rest_fraction, p, d);
  };
  auto shifted = [&](const double d[3], double a) {
    return ThreeCompartmentState{s.active + a * d[0], s.fatigued + a * d[1], s.resting + a * d[2]};
  };
  double k1[3], k2[3], k3[3], k4[3];
  eval(s, 0.0, k1);
  eval(shifted(k1, 0.5 * h), 0.5 * h, k2);
  eval(shifted(k2, 0.5 * h), 0.5 * h, k3);
  eval(shifted(k3, h), h, k4);
  s.active += h / 6.0 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]);
  s.fatigued += h / 6.0 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]);
  s.resting += h / 6.0 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2]);
}

}  // namespace

void three_compartment_step(ThreeCompartmentState& s, double target, bool rest,
                            const ThreeCompartmentParams& p, double dt) {
  // The rest flag is given, so the threshold is chosen to reproduce it.
  rk4_3cc(s, p, rest ? kInfinity : -kInfinity, dt, [&](double) { return target; });
}

// ---- simulation -------------------------------------------------------------------------

double remaining_fraction(double capacity, double load, double mvc) {
  if (load >= mvc) return 0.0;
  return std::clamp((capacity - load) / (mvc - load), 0.0, 1.0);
}

namespace {

void check_history(const std::vector<FatigueChannel>& channels, const LoadHistory& h) {
  if (h.time.empty()) throw InputError("load history: no time stamps");
  if (h.load.size() != channels.size())
    throw InputError("load history: " + std::to_string(h.load.size()) + " load columns for " +
                     std::to_string(channels.size()) + " channels");
  for (std::size_t i = 0; i < h.time.size(); ++i) {
    if (!std::isfinite(h.time[i])) throw InputError("load history: time " + std::to_string(i) + " is not finite");
    if (i > 0 && h.time[i] < h.time[i - 1])
      throw InputError("load history: time decreases at sample " + std::to_string(i));
  }
  for (std::size_t c = 0; c < channels.size(); ++c) {
    if (!(channels[c].mvc > 0)) throw InputError("channel '" + channels[c].name + "': mvc must be > 0");
    if (h.load[c].size() != h.time.size())
      throw InputError("load history: channel '" + channels[c].name + "' has " +
                       std::to_string(h.load[c].size()) + " samples for " +
                       std::to_string(h.time.size()) + " time stamps");
    for (double L : h.load[c])
      if (!std::isfinite(L) || L < 0)
        throw InputError("load history: channel '" + channels[c].name +
                         "' has a negative or non-finite load");
  }
}

// First s in (0, len] where g(s) <= 0, given g(0) > 0; kInfinity when none is found.
// g is sampled at 32 points, then the first sign change is bisected.
template <class G>
double first_crossing(G g, double len) {
  constexpr int kSamples = 32;
  double prev = 0.0;
  for (int i = 1; i <= kSamples; ++i) {
    const double s = len * i / kSamples;
    if (g(s) <= 0) {
      double lo = prev, hi = s;
      for (int it = 0; it < 200 && hi - lo > 1e-15 * (1 + hi); ++it) {
        const double mid = 0.5 * (lo + hi);
        (g(mid) > 0 ? lo : hi) = mid;
      }
      return hi;
    }
    prev = s;
  }
  return kInfinity;
}

// Ma's model over one interval of length dt where the load goes linearly from L0 to L1
// (L0 == L1 for a held load). Updates the capacity c; returns the time from the interval's
// start at which c first falls to the load (kInfinity if it does not).
double advance_ma(const FatigueChannel& ch, double& c, double L0, double L1, double dt) {
  const double thr = ch.rest_fraction * ch.mvc;
  const double slope = (L1 - L0) / dt;
  // Split at the rest threshold (a linear load crosses it at most once).
  std::array<double, 3> cuts = {0.0, dt, dt};
  int pieces = 1;
  if ((L0 - thr) * (L1 - thr) < 0) {
    cuts[1] = (thr - L0) / slope;
    pieces = 2;
  }
  double crossing = kInfinity;
  for (int p = 0; p < pieces; ++p) {
    const double a = cuts[p], b = cuts[p + 1], len = b - a;
    if (len <= 0) continue;
    const double La = L0 + slope * a, Lb = L0 + slope * b;
    if (0.5 * (La + Lb) <= thr) {  // at rest
      c = ch.mvc - (ch.mvc - c) * std::exp(-ch.ma.R * len);
      continue;
    }
    const double rate = ch.ma.k / ch.mvc;
    if (!std::isfinite(crossing) && c > La) {
      double s;
      if (La == Lb) {
        s = c > La ? std::log(c / La) / (rate * La) : 0.0;
        if (!(s <= len)) s = kInfinity;
      } else {
        const double c0 = c;
        s = first_crossing(
            [&](double x) { return c0 * std::exp(-rate * (La * x + 0.5 * (Lb - La) / len * x * x)) - (La + (Lb - La) / len * x); },
            len);
      }
      if (std::isfinite(s)) crossing = a + s;
    } else if (!std::isfinite(crossing) && c <= La) {
      crossing = a;
    }
    c *= std::exp(-rate * 0.5 * (La + Lb) * len);
  }
  return crossing;
}

// The three-compartment model over one interval (RK4 substeps). Returns the crossing time of
// capacity and load from the interval's start (kInfinity if none).
double advance_3cc(const FatigueChannel& ch, ThreeCompartmentState& s, double L0, double L1,
                   double dt, double max_step) {
  const int n = std::max(1, static_cast<int>(std::ceil(dt / max_step - 1e-9)));
  const double h = dt / n;
  const double f0 = L0 / ch.mvc, df = (L1 - L0) / ch.mvc / dt;
  double crossing = kInfinity;
  for (int j = 0; j < n; ++j) {
    const double t0 = j * h;
    const double g0 = s.capacity() - (f0 + df * t0);
    rk4_3cc(s, ch.tcc, ch.rest_fraction, h, [&](double tau) { return f0 + df * (t0 + tau); });
    const double g1 = s.capacity() - (f0 + df * (t0 + h));
    if (!std::isfinite(crossing) && g0 > 0 && g1 <= 0) crossing = t0 + h * g0 / (g0 - g1);
  }
  return crossing;
}

}  // namespace

FatigueResult simulate_fatigue(const std::vector<FatigueChannel>& channels, const LoadHistory& h,
                               const FatigueOptions& options) {
  check_history(channels, h);
  if (!(options.max_step > 0)) throw InputError("fatigue options: max_step must be > 0");
  const std::size_t n = h.time.size(), m = channels.size();
  FatigueResult r;
  r.time = h.time;
  r.channels.resize(m);
  for (std::size_t c = 0; c < m; ++c) {
    const FatigueChannel& ch = channels[c];
    ChannelCurve& out = r.channels[c];
    out.capacity.resize(n);
    out.remaining.resize(n);
    double cap = ch.mvc;
    ThreeCompartmentState s;
    for (std::size_t i = 0; i < n; ++i) {
      if (i > 0) {
        const double dt = h.time[i] - h.time[i - 1];
        if (dt > 0) {
          const double L0 = h.load[c][i - 1];
          const double L1 = options.interpolation == LoadInterpolation::linear ? h.load[c][i] : L0;
          double cross;
          if (options.model == FatigueModel::ma) {
            cross = advance_ma(ch, cap, L0, L1, dt);
          } else {
            cross = advance_3cc(ch, s, L0, L1, dt, options.max_step);
            cap = s.capacity() * ch.mvc;
          }
          if (!std::isfinite(out.endurance) && std::isfinite(cross)) out.endurance = h.time[i - 1] + cross;
        }
      }
      const double L = h.load[c][i];
      if (!std::isfinite(out.endurance) && L > ch.rest_fraction * ch.mvc && cap <= L) out.endurance = h.time[i];
      out.capacity[i] = cap;
      out.remaining[i] = remaining_fraction(cap, L, ch.mvc);
    }
    out.min_capacity = *std::min_element(out.capacity.begin(), out.capacity.end());
    if (out.endurance < r.endurance) {
      r.endurance = out.endurance;
      r.endurance_channel = static_cast<int>(c);
    }
  }
  r.remaining_force.assign(n, 100.0);
  r.limiting_channel.assign(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t c = 0; c < m; ++c) {
      const double v = 100.0 * r.channels[c].remaining[i];
      if (v < r.remaining_force[i] || r.limiting_channel[i] < 0) {
        r.remaining_force[i] = v;
        r.limiting_channel[i] = static_cast<int>(c);
      }
    }
    if (r.remaining_force[i] < r.min_remaining_force) {
      r.min_remaining_force = r.remaining_force[i];
      r.time_of_min = h.time[i];
    }
  }
  if (m == 0) r.min_remaining_force = 100.0;
  return r;
}

}  // namespace manikin
