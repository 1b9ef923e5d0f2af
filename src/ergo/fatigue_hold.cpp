// A constant hold, what `manikin fatigue` prints: simulate_hold (a relative load held through
// simulate_fatigue, with the closed-form endurance beside the integrated one) and the hold
// curve's output as JSON (hold_curve_json) and as a short text report (hold_curve_text).
#include "manikin/fatigue.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace manikin {

namespace {

std::string format_seconds(double s) {
  if (!std::isfinite(s)) return "inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.1f s (%.2f min)", s, s / 60.0);
  return buf;
}

}  // namespace

// ---- holds ------------------------------------------------------------------------------

HoldCurve simulate_hold(FatigueModel model, const FatigueChannel& channel, double load, double duration,
                        int points) {
  if (!(load >= 0 && load <= 1)) throw InputError("load must be a fraction of MVC between 0 and 1");
  if (points < 2) throw InputError("a hold curve needs at least 2 points");
  if (!std::isfinite(duration)) throw InputError("duration must be finite");
  HoldCurve out;
  out.model = model;
  out.joint = channel.name;
  out.load = load;
  out.channel = channel;
  out.channel.mvc = 1.0;
  const FatigueChannel& ch = out.channel;
  out.endurance_closed_form = model == FatigueModel::ma
                                  ? ma_endurance_time(load, ch.ma.k)
                                  : three_compartment_endurance_time(load, ch.tcc.F, ch.tcc.R);
  if (duration <= 0) {
    if (std::isfinite(out.endurance_closed_form) && out.endurance_closed_form > 0)
      duration = 1.5 * out.endurance_closed_form;
    else if (model == FatigueModel::three_compartment)
      duration = 3.0 / ch.tcc.R;
    else
      duration = 60.0;  // f = 0 (nothing happens) or f = 1 (fails at once)
  }
  out.duration = duration;
  FatigueOptions opt;
  opt.model = model;
  const double dt = duration / (points - 1);
  LoadHistory hist;
  for (int i = 0; i < points; ++i) hist.time.push_back(dt * i);
  // Extend beyond the duration, same spacing, until the closed-form endurance is passed
  // (at most 10^6 samples), so the integrated endurance is found whatever the duration.
  if (std::isfinite(out.endurance_closed_form)) {
    const double horizon = 1.1 * out.endurance_closed_form + dt;
    while (hist.time.back() < horizon && hist.time.size() < 1000000) hist.time.push_back(hist.time.back() + dt);
  }
  hist.load.assign(1, std::vector<double>(hist.time.size(), load));
  const FatigueResult r = simulate_fatigue({ch}, hist, opt);
  out.endurance = r.endurance;
  for (int i = 0; i < points; ++i) {
    out.time.push_back(r.time[i]);
    out.capacity.push_back(r.channels[0].capacity[i]);
    out.remaining.push_back(r.remaining_force[i]);
  }
  return out;
}

HoldCurve simulate_hold(FatigueModel model, const std::string& joint, double load, double duration,
                        int points) {
  return simulate_hold(model, relative_channel(joint), load, duration, points);
}

std::string hold_curve_json(const HoldCurve& c) {
  using json = nlohmann::ordered_json;
  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  json j;
  j["model"] = fatigue_model_name(c.model);
  j["joint"] = c.joint;
  j["load"] = c.load;
  if (c.model == FatigueModel::ma)
    j["parameters"] = {{"k_per_s", c.channel.ma.k}, {"R_per_s", c.channel.ma.R}};
  else
    j["parameters"] = {{"F_per_s", c.channel.tcc.F}, {"R_per_s", c.channel.tcc.R}, {"r", c.channel.tcc.r},
                       {"LD_per_s", c.channel.tcc.LD}, {"LR_per_s", c.channel.tcc.LR}};
  j["endurance_s"] = num(c.endurance);
  j["endurance_closed_form_s"] = num(c.endurance_closed_form);
  j["duration_s"] = c.duration;
  json curve = json::array();
  for (std::size_t i = 0; i < c.time.size(); ++i)
    curve.push_back({{"t", c.time[i]}, {"capacity", c.capacity[i]}, {"remaining_percent", c.remaining[i]}});
  j["curve"] = std::move(curve);
  return j.dump(2);
}

std::string hold_curve_text(const HoldCurve& c, int rows) {
  std::ostringstream o;
  char buf[160];
  o << "model " << fatigue_model_name(c.model) << ", joint " << c.joint << ", load "
    << c.load * 100 << " % MVC\n";
  if (c.model == FatigueModel::ma) {
    std::snprintf(buf, sizeof buf, "parameters: k = %.6g /s (%.4g /min), R = %.6g /s\n", c.channel.ma.k,
                  c.channel.ma.k * 60, c.channel.ma.R);
  } else {
    std::snprintf(buf, sizeof buf, "parameters: F = %.6g /s, R = %.6g /s, r = %g, LD = LR = %g /s\n",
                  c.channel.tcc.F, c.channel.tcc.R, c.channel.tcc.r, c.channel.tcc.LD);
  }
  o << buf;
  o << "endurance (integrated): " << format_seconds(c.endurance) << "\n";
  o << "endurance (closed form): " << format_seconds(c.endurance_closed_form) << "\n";
  o << "      t (s)   capacity (% MVC)   F_R (%)\n";
  const int n = static_cast<int>(c.time.size());
  rows = std::clamp(rows, 2, n);
  for (int r = 0; r < rows; ++r) {
    const int i = static_cast<int>(std::lround(static_cast<double>(r) * (n - 1) / (rows - 1)));
    std::snprintf(buf, sizeof buf, "%11.1f   %16.2f   %7.2f\n", c.time[i], 100 * c.capacity[i], c.remaining[i]);
    o << buf;
  }
  return o.str();
}

}  // namespace manikin
