// Muscle fatigue and recovery per joint and direction, driven by a joint-torque history.
//
// Two models behind one interface (FatigueModel, chosen per study by "ma" | "3cc"):
//
//  - Ma, Chablat, Bennis, Zhang (2009, Int J Ind Ergon 39:211-220), the design paper's model.
//    The capacity F_cem (N m) of a joint action falls while it is loaded and recovers at rest:
//        loaded:  dF_cem/dt = -k (F_cem / MVC) F_load
//        at rest: dF_cem/dt =  R (MVC - F_cem)
//    "At rest" means F_load <= rest_fraction * MVC (FatigueChannel::rest_fraction, default 0:
//    only an unloaded joint recovers; a held load however small keeps fatiguing it). Both
//    equations are linear in F_cem, so each interval of the history is integrated in closed
//    form: F_cem(t1) = F_cem(t0) exp(-(k/MVC) * integral of F_load dt) while loaded and
//    MVC - (MVC - F_cem(t0)) exp(-R (t1 - t0)) at rest. The integral of the load is exact for
//    both interpolations (LoadInterpolation), so the result is exact for any time step.
//    Maximum endurance time at a constant relative load f = F_load/MVC: MET = -ln(f) / (k f).
//
//  - Three-compartment model (Xia & Frey-Law 2008; joint parameters of Frey-Law, Looft,
//    Heitsman 2012; rest recovery "3CC-r" of Looft et al. 2018, J Biomech 77:16-25). Fractions of the motor-unit pool:
//    active MA, fatigued MF, resting MR (MA + MF + MR = 1), target load TL = F_load / MVC:
//        dMA/dt = C - F MA,   dMF/dt = F MA - R' MF,   dMR/dt = -C + R' MF
//    C = LD (TL - MA) if MA < TL and MR > TL - MA;  LD MR if MA < TL and MR <= TL - MA;
//    LR (TL - MA) if MA >= TL.  R' = r R at rest (same rest rule as above), R otherwise.
//    Capacity (residual capacity) = (MA + MR) MVC = (1 - MF) MVC. Integrated by classical
//    fourth-order Runge-Kutta with steps of at most FatigueOptions::max_step (10 ms).
//    Closed-form endurance at constant TL = f (the reference's derivation, MA = TL while
//    tracking): ET = -ln(1 - R (1 - f) / (F f)) / R, finite only when R (1 - f) < F f;
//    otherwise the load is sustainable and MF tends to F f / R.
//
// Remaining-force index of the design paper, over the loaded joint actions i:
//     F_R(t) = min_i (F_cem,i(t) - F_load,i(t)) / (MVC_i - F_load,i(t)) * 100 %
// clamped to [0, 100] % (0 once the capacity of a joint action has fallen to its load).
// Endurance from the integration: the first time F_cem <= F_load in any channel.
//
// Joint-specific fatigue rates: Frey-Law & Avin (2010, Ergonomics 53:109-129) power curves
// ET = b0 f^b1 (s) per joint group; Ma's k per group is the least-squares fit of ln MET to
// ln ET over 15-80 % MVC (closed form, calibrate_ma_k). docs/validation.md states the error.
//
// MVC per joint action (default_mvc, strength.hpp): published strength regressions and means,
// scaled to the member by sex, stature and body mass. Time in s, torque in N m.
//
// The code, one concept a file: src/ergo/fatigue_models.cpp (the models, simulate_fatigue),
// src/ergo/fatigue_calibration.cpp (joint groups, Frey-Law & Avin curves, the calibration and
// the channels' defaults), src/ergo/strength.cpp (MVC), src/ergo/fatigue_hold.cpp (a constant
// hold and its JSON / text output).
#pragma once

#include "manikin/strength.hpp"

#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace manikin {

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

// ---- model choice -----------------------------------------------------------------------

enum class FatigueModel { ma, three_compartment };
// "ma" | "3cc" (also "three-compartment"); throws InputError otherwise.
FatigueModel fatigue_model_from_string(const std::string& name);
const char* fatigue_model_name(FatigueModel model);  // "ma" | "3cc"

// ---- joint groups and the Frey-Law & Avin endurance curves -------------------------------

// The joint groups of Frey-Law & Avin 2010 (Table 2). `grip` is their "grip (hand)".
enum class JointGroup { all, ankle, trunk, elbow, grip, knee, shoulder };
inline constexpr int kJointGroupCount = 7;
// "all" | "ankle" | "trunk" | "elbow" | "grip" (also "hand") | "knee" | "shoulder";
// throws InputError otherwise.
JointGroup joint_group_from_string(const std::string& name);
const char* joint_group_name(JointGroup group);

// ET (s) = b0 * f^b1, f = fraction of MVC; fitted by the authors over 10-100 % MVC.
struct PowerLawCurve {
  double b0 = 0, b1 = 0, r2 = 0;
};
const PowerLawCurve& frey_law_avin_curve(JointGroup group);
double power_law_endurance(const PowerLawCurve& curve, double f);  // s

// The relative loads a calibration or a comparison runs over: `points` values evenly spaced
// from f_lo to f_hi inclusive.
struct LoadRange {
  double f_lo = 0.15, f_hi = 0.80;
  int points = 66;  // 1 % MVC apart
  std::vector<double> values() const;
};

// How well an endurance model follows a curve over a range: relative error
// (model - curve) / curve at each load.
struct CurveError {
  double rms_rel = 0;     // root mean square of the relative error
  double max_rel = 0;     // largest |relative error|
  double worst_f = 0;     // load where it occurs
  double mean_rel = 0;    // mean signed relative error (bias)
};
CurveError endurance_error(const PowerLawCurve& curve, const std::function<double(double)>& model_et,
                           const LoadRange& range = {});

// ---- Ma et al. 2009 ---------------------------------------------------------------------

struct MaParams {
  double k = 1.0 / 60.0;  // fatigue rate, s^-1 (the design paper's Table 1: 1 min^-1)
  // Recovery rate, s^-1. The design paper gives R = 2.4 (after Liu, Brown, Yue 2002) without
  // a unit; read as min^-1 here (UNVERIFIED: override it when you know better).
  double R = 2.4 / 60.0;
};
// MET (s) = -ln(f) / (k f); +inf for f <= 0, 0 for f >= 1.
double ma_endurance_time(double f, double k);
// F_cem / MVC after t s at constant relative load f, from full capacity: exp(-k f t).
double ma_capacity(double f, double k, double t);
// F_cem / MVC after t s of rest starting from c0 (fraction of MVC): 1 - (1 - c0) exp(-R t).
double ma_recovery(double c0, double R, double t);
// Validation helper, independent of the closed form: endurance (s) from a classical RK4
// integration of dF/dt = -k f F (F in fractions of MVC, from 1) with fixed step dt until
// F <= f, the crossing located by cubic Hermite interpolation within the last step.
double ma_endurance_rk4(double f, double k, double dt);
// Least-squares k (s^-1) of ln MET(f; k) against ln ET of the curve over the range:
// ln k = mean over f of [ln(-ln f / f) - ln(b0 f^b1)] (the model is linear in ln k).
double calibrate_ma_k(const PowerLawCurve& curve, const LoadRange& range = {});
// {k = calibrate_ma_k(Frey-Law & Avin curve of the group), R = MaParams{}.R}.
MaParams ma_params(JointGroup group);

// ---- three-compartment model ------------------------------------------------------------

struct ThreeCompartmentParams {
  double F = 0.0182, R = 0.00168;  // s^-1 (defaults: shoulder)
  double r = 15.0;                 // rest-recovery multiplier of 3CC-r (about 30 for hand/wrist)
  double LD = 10.0, LR = 10.0;     // controller gains, s^-1
};
// Published F, R per group (ergonomics-facts.md section 3): shoulder, elbow, ankle from the
// 2012 paper; knee, trunk, grip UNVERIFIED there; `all` has no published pair and is fitted
// here to the Frey-Law & Avin "all joints" curve (calibrate_three_compartment). r = 30 for
// `grip`, 15 otherwise.
ThreeCompartmentParams three_compartment_params(JointGroup group);
// "published" | "UNVERIFIED" | "fitted here"
const char* three_compartment_status(JointGroup group);
// Closed-form endurance (s) at constant TL = f; +inf when R (1 - f) >= F f (sustainable),
// 0 for f >= 1.
double three_compartment_endurance_time(double f, double F, double R);
// Steady fatigued fraction of a sustainable constant load: F f / R (valid when
// R (1 - f) >= F f).
double three_compartment_steady_fatigue(double f, double F, double R);
// Least-squares fit of ln ET (closed form) to ln ET of the curve over the range, in
// (ln F, ln R) by Nelder-Mead; r, LD, LR keep their defaults.
ThreeCompartmentParams calibrate_three_compartment(const PowerLawCurve& curve,
                                                   const LoadRange& range = {});

struct ThreeCompartmentState {
  double active = 0, fatigued = 0, resting = 1;  // MA, MF, MR
  double capacity() const { return 1.0 - fatigued; }  // MA + MR, fraction of MVC
};
// d(MA, MF, MR)/dt at target load `target` (fraction of MVC); `rest` multiplies R by r.
void three_compartment_derivative(const ThreeCompartmentState& s, double target, bool rest,
                                  const ThreeCompartmentParams& p, double d[3]);
// One classical RK4 step of length dt at a constant target load.
void three_compartment_step(ThreeCompartmentState& s, double target, bool rest,
                            const ThreeCompartmentParams& p, double dt);

// ---- joint actions (strength.hpp) and their endurance groups ----------------------------

// The endurance group a joint action is calibrated on: shoulder, elbow, trunk, knee, ankle as
// named; wrist -> grip (the closest group); neck and hip -> all (no group of their own).
JointGroup joint_group_of(JointAction action);

// ---- channels, histories, simulation ----------------------------------------------------

// One joint action followed over time: its strength and both models' parameters.
struct FatigueChannel {
  std::string name;            // e.g. "r_shoulder_flexion"
  double mvc = 1.0;            // N m (1 for loads given as fractions of MVC)
  MaParams ma;
  ThreeCompartmentParams tcc;
  double rest_fraction = 0.0;  // at rest while F_load <= rest_fraction * mvc
};
// A channel of a member's joint action: mvc = default_mvc (throws InputError when there is no
// default: set mvc yourself), ma = ma_params(group), tcc = three_compartment_params(group).
FatigueChannel fatigue_channel(JointAction action, const Member& member,
                               const StrengthOptions& options = {});
// A channel with mvc = 1 for a joint group or a joint action name ("shoulder", "elbow",
// "elbow_flexion", ...; loads are then fractions of MVC). Throws InputError on other names.
FatigueChannel relative_channel(const std::string& joint);
FatigueChannel relative_channel(JointGroup group);

// How the load between two time stamps is read: `previous` holds the earlier sample's load
// up to the next stamp (a step history); `linear` interpolates. A repeated time stamp makes a
// step in either mode.
enum class LoadInterpolation { previous, linear };

struct LoadHistory {
  std::vector<double> time;                 // s, non-decreasing
  std::vector<std::vector<double>> load;    // load[channel][sample], N m, >= 0
};

struct FatigueOptions {
  FatigueModel model = FatigueModel::ma;
  LoadInterpolation interpolation = LoadInterpolation::previous;
  double max_step = 0.01;  // s, RK4 step bound of the three-compartment model
};

struct ChannelCurve {
  std::vector<double> capacity;    // F_cem (N m) at each time stamp
  std::vector<double> remaining;   // (F_cem - F_load) / (MVC - F_load), clamped to [0, 1]
  double endurance = kInfinity;    // first time (s, on the history's clock) F_cem <= F_load
  double min_capacity = 0;         // N m
};
struct FatigueResult {
  std::vector<double> time;               // the history's time stamps
  std::vector<ChannelCurve> channels;
  std::vector<double> remaining_force;    // F_R(t), %
  std::vector<int> limiting_channel;      // channel giving the minimum at each stamp
  double min_remaining_force = 100.0;     // %
  double time_of_min = 0;                 // s
  double endurance = kInfinity;           // earliest channel endurance, s
  int endurance_channel = -1;
};
// Integrates every channel over the history from full capacity at time[0]. Throws InputError
// on an inconsistent history (sizes, decreasing time, negative or non-finite loads) or a
// channel with mvc <= 0.
FatigueResult simulate_fatigue(const std::vector<FatigueChannel>& channels,
                               const LoadHistory& history, const FatigueOptions& options = {});

// (capacity - load) / (mvc - load), clamped to [0, 1]; 0 when load >= mvc.
double remaining_fraction(double capacity, double load, double mvc);

// ---- a constant hold (what `manikin fatigue` prints) ------------------------------------

struct HoldCurve {
  FatigueModel model = FatigueModel::ma;
  std::string joint;
  double load = 0;                          // fraction of MVC
  FatigueChannel channel;                   // the parameters used (mvc = 1)
  double endurance = kInfinity;             // s, from the integration (simulate_fatigue)
  double endurance_closed_form = kInfinity; // s, MET (ma) or the 3CC closed form
  double duration = 0;                      // s, span of the curve
  std::vector<double> time;                 // s
  std::vector<double> capacity;             // F_cem / MVC
  std::vector<double> remaining;            // F_R, %
};
// A hold of relative load `load` (0 <= load <= 1) for `duration` s (<= 0: 1.5 times the
// endurance when finite; for a sustainable 3CC load 3/R, 95 % of the way to steady state),
// sampled at `points` >= 2 evenly spaced times. The endurance is integrated over a horizon
// long enough to reach it whatever the duration. Throws InputError on bad arguments.
HoldCurve simulate_hold(FatigueModel model, const FatigueChannel& channel, double load,
                        double duration = 0, int points = 101);
HoldCurve simulate_hold(FatigueModel model, const std::string& joint, double load,
                        double duration = 0, int points = 101);
// {"model", "joint", "load", "parameters", "endurance_s", "endurance_closed_form_s",
//  "duration_s", "curve": [{"t", "capacity", "remaining_percent"}]}; infinite times are null.
std::string hold_curve_json(const HoldCurve& curve);
// A short human-readable report: parameters, endurance, and the curve as a table of `rows`
// (evenly sub-sampled).
std::string hold_curve_text(const HoldCurve& curve, int rows = 11);

}  // namespace manikin
