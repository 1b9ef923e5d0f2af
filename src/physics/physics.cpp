// The MuJoCo side of the physics layer (the only file that includes MuJoCo): the model loaded
// from the MJCF text, forward kinematics, inverse dynamics with a hand load, and the replay.
#include "manikin/physics.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <list>
#include <mutex>
#include <stdexcept>

#include "mjcf_names.hpp"

namespace manikin {

using physics_detail::MjcfNames;

struct PhysicsModel::Impl {
  Robot robot;
  std::string xml;
  mjModel* m = nullptr;      // the model as written: contacts and joint limits on
  mjModel* m_inv = nullptr;  // its copy for inverse dynamics: constraints off
  std::vector<int> frame_body;              // MuJoCo body of each frame
  std::vector<int> dof_qpos, dof_qvel;      // our DOF k -> qpos / qvel address
  std::vector<int> link_geom;               // MuJoCo geom of each link
  std::vector<std::string> geom_label;      // per MuJoCo geom: the link's or obstacle's name
  std::vector<bool> geom_scene;             // per MuJoCo geom: part of the scene
  std::vector<std::string> dof_names;

  ~Impl() {
    if (m_inv) mj_deleteModel(m_inv);
    if (m) mj_deleteModel(m);
  }
};

struct PhysicsData::Impl {
  const PhysicsModel::Impl* model = nullptr;
  mjData* d = nullptr;        // kinematics, inverse dynamics, the replay's state
  mjData* scratch = nullptr;  // the replay's controller
  KinematicData kin;          // our forward kinematics (the replay's reference hand)
  std::vector<mjtNum> jacp;   // 3 x nv
  std::vector<mjtNum> rne;    // nv: the replay controller's Newton-Euler forces

  ~Impl() {
    if (scratch) mj_deleteData(scratch);
    if (d) mj_deleteData(d);
  }
};

namespace {

// mj_loadXML keeps global state (the last parsed XML); one load at a time.
std::mutex& load_mutex() {
  static std::mutex m;
  return m;
}

// Compiled models by their MJCF text, the most recent 32. Compiling takes about 20 ms and one
// at a time (above), and a design study compiles the same member's model once per design
// point; a copy of the compiled model (mj_copyModel) is the same model, bit for bit.
class ModelCache {
 public:
  ~ModelCache() {
    for (auto& e : entries_) mj_deleteModel(e.second);
  }
  mjModel* copy_of(const std::string& xml) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto it = entries_.begin(); it != entries_.end(); ++it)
      if (it->first == xml) {
        entries_.splice(entries_.begin(), entries_, it);
        return mj_copyModel(nullptr, it->second);
      }
    return nullptr;
  }
  void keep(const std::string& xml, const mjModel* m) {
    std::lock_guard<std::mutex> lock(mutex_);
    entries_.emplace_front(xml, mj_copyModel(nullptr, m));
    if (entries_.size() > 32) {
      mj_deleteModel(entries_.back().second);
      entries_.pop_back();
    }
  }

 private:
  std::mutex mutex_;
  std::list<std::pair<std::string, mjModel*>> entries_;
};

ModelCache& model_cache() {
  static ModelCache cache;
  return cache;
}

mjModel* load_from_memory(const std::string& xml) {
  if (mjModel* cached = model_cache().copy_of(xml)) return cached;
  const char* name = "manikin_model.xml";
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0)
    throw std::runtime_error("MuJoCo: cannot make the in-memory model file");
  const int i = mj_findFileVFS(vfs.get(), name);
  std::memcpy(vfs->filedata[i], xml.data(), xml.size());
  char error[2048] = "";
  mjModel* m = nullptr;
  {
    std::lock_guard<std::mutex> lock(load_mutex());
    m = mj_loadXML(name, vfs.get(), error, sizeof error);
  }
  mj_deleteVFS(vfs.get());
  if (!m) throw std::invalid_argument(std::string("MuJoCo rejects the model: ") + error);
  model_cache().keep(xml, m);
  return m;
}

// ---- the contact filter --------------------------------------------------------------------
//
// MuJoCo 2.2 tests every geom of the world body against every robot geom at every step, and a
// robot geom against another body's whenever their bodies' boxes meet; a pair passes on to its
// narrow phase (mjc_CapsuleBox, libccd for meshes: the replay's most expensive part) when its
// bounding spheres meet, and a long desk's sphere holds most of a seated person's arm. This
// callback (mjcb_contactfilter, MuJoCo's hook for replacing its filter) first applies MuJoCo's
// own filter (mj_contactFilter of engine_collision_driver.c, which a callback replaces), then
// leaves out a pair whose world-aligned boxes are farther apart than the pair's margin: its
// geoms are then farther apart than that too, so its narrow phase would have found no contact.
// The contacts, and everything after them, are the same bit for bit; only the work is less.

// The world-aligned box of geom g at data d's kinematics (false: no finite box known here, a
// plane or height field, or a mesh of many vertices, which MuJoCo's own sphere test handles).
bool geom_world_box(const mjModel* m, const mjData* d, int g, mjtNum lo[3], mjtNum hi[3]) {
  const mjtNum* p = d->geom_xpos + 3 * g;
  const mjtNum* R = d->geom_xmat + 9 * g;  // row-major: R[3 * i + j]
  const mjtNum* s = m->geom_size + 3 * g;
  mjtNum ext[3];
  switch (m->geom_type[g]) {
    case mjGEOM_SPHERE:
      for (int i = 0; i < 3; ++i) ext[i] = s[0];
      break;
    case mjGEOM_CAPSULE:
    case mjGEOM_CYLINDER:  // within its capsule's box
      for (int i = 0; i < 3; ++i) ext[i] = std::abs(R[3 * i + 2]) * s[1] + s[0];
      break;
    case mjGEOM_BOX:
    case mjGEOM_ELLIPSOID:  // within the box of its bounding box
      for (int i = 0; i < 3; ++i)
        ext[i] = std::abs(R[3 * i]) * s[0] + std::abs(R[3 * i + 1]) * s[1] + std::abs(R[3 * i + 2]) * s[2];
      break;
    case mjGEOM_MESH: {
      const int mesh = m->geom_dataid[g];
      const int nv = mesh >= 0 ? m->mesh_vertnum[mesh] : 0;
      if (nv <= 0 || nv > 64) return false;  // a triangle's prism has 6
      const float* v = m->mesh_vert + 3 * m->mesh_vertadr[mesh];
      for (int i = 0; i < 3; ++i) lo[i] = hi[i] = p[i];
      for (int k = 0; k < nv; ++k)
        for (int i = 0; i < 3; ++i) {
          const mjtNum w = p[i] + R[3 * i] * v[3 * k] + R[3 * i + 1] * v[3 * k + 1] + R[3 * i + 2] * v[3 * k + 2];
          lo[i] = std::min(lo[i], w);
          hi[i] = std::max(hi[i], w);
        }
      // the floats' rounding: a micrometre more on every side
      for (int i = 0; i < 3; ++i) {
        lo[i] -= 1e-6;
        hi[i] += 1e-6;
      }
      return true;
    }
    default:
      return false;
  }
  for (int i = 0; i < 3; ++i) {
    lo[i] = p[i] - ext[i];
    hi[i] = p[i] + ext[i];
  }
  return true;
}

int exact_contact_filter(const mjModel* m, mjData* d, int g1, int g2) {
  // MuJoCo's filter: contype / conaffinity, one weld body, a weld body and its parent's
  const int w1 = m->body_weldid[m->geom_bodyid[g1]], w2 = m->body_weldid[m->geom_bodyid[g2]];
  if (!(m->geom_contype[g1] & m->geom_conaffinity[g2]) && !(m->geom_contype[g2] & m->geom_conaffinity[g1])) return 1;
  if (w1 == w2) return 1;
  const bool filter_parent = !(m->opt.disableflags & mjDSBL_FILTERPARENT) && w1 && w2;
  if (filter_parent && (w1 == m->body_weldid[m->body_parentid[w2]] || w2 == m->body_weldid[m->body_parentid[w1]]))
    return 1;
  // the boxes, apart by more than the margin MuJoCo will use (not when the options override it)
  if (m->opt.enableflags & mjENBL_OVERRIDE) return 0;
  mjtNum lo1[3], hi1[3], lo2[3], hi2[3];
  if (!geom_world_box(m, d, g1, lo1, hi1) || !geom_world_box(m, d, g2, lo2, hi2)) return 0;
  const mjtNum margin = std::max(m->geom_margin[g1], m->geom_margin[g2]);
  for (int i = 0; i < 3; ++i)
    if (lo1[i] > hi2[i] + margin || lo2[i] > hi1[i] + margin) return 1;
  return 0;
}

const char* warning_name(int i) {
  static const char* names[] = {"inertia", "contactfull", "cnstrfull", "vgeomfull",
                                "badqpos", "badqvel",     "badqacc",   "badctrl"};
  return i >= 0 && i < static_cast<int>(sizeof names / sizeof names[0]) ? names[i] : "unknown";
}

void set_state(const PhysicsModel::Impl& M, mjData* d, const VecX& q, const VecX* qd, const VecX* qdd) {
  const int n = static_cast<int>(M.dof_qpos.size());
  if (q.size() != n || (qd && qd->size() != n) || (qdd && qdd->size() != n))
    throw std::invalid_argument("physics: posture of " + std::to_string(q.size()) + " values for " +
                                std::to_string(n) + " joints");
  for (int k = 0; k < n; ++k) {
    d->qpos[M.dof_qpos[static_cast<size_t>(k)]] = q[k];
    d->qvel[M.dof_qvel[static_cast<size_t>(k)]] = qd ? (*qd)[k] : 0.0;
    d->qacc[M.dof_qvel[static_cast<size_t>(k)]] = qdd ? (*qdd)[k] : 0.0;
  }
}

int load_frame(const PhysicsModel::Impl& M, const HandLoad& load) {
  const int f = M.robot.model.frame_or_end_effector(load.frame);
  if (f < 0 || f >= M.robot.model.num_frames()) throw std::invalid_argument("hand load: no frame " + std::to_string(f));
  return f;
}

// World position of the load point, from d's kinematics.
Vec3 load_point(const PhysicsModel::Impl& M, const mjData* d, int frame, const Vec3& point) {
  const int b = M.frame_body[static_cast<size_t>(frame)];
  Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d->xmat + 9 * b);
  return Eigen::Map<const Vec3>(d->xpos + 3 * b) + R * point;
}

// After mj_inverse on d (model m_inv): the force the load applies to the robot, in world
// axes (the force, plus the carried mass's weight and inertial force m (g - a)).
Vec3 load_force(const PhysicsModel::Impl& M, mjData* d, int frame, const HandLoad& load) {
  Vec3 F = load.force;
  if (load.mass != 0.0) {
    const int b = M.frame_body[static_cast<size_t>(frame)];
    mj_rnePostConstraint(M.m_inv, d);  // body accelerations (cacc) from qacc
    mjtNum acc[6], vel[6];
    // At the body's origin, world axes: angular then linear; the linear part is the point's
    // acceleration minus gravity (MuJoCo starts the recursion at -g).
    mj_objectAcceleration(M.m_inv, d, mjOBJ_XBODY, b, acc, 0);
    mj_objectVelocity(M.m_inv, d, mjOBJ_XBODY, b, vel, 0);
    const Vec3 alpha(acc[0], acc[1], acc[2]), a0(acc[3], acc[4], acc[5]), w(vel[0], vel[1], vel[2]);
    const Vec3 r = load_point(M, d, frame, load.point) - Eigen::Map<const Vec3>(d->xpos + 3 * b);
    const Vec3 a_minus_g = a0 + alpha.cross(r) + w.cross(w.cross(r));
    F -= load.mass * a_minus_g;
  }
  return F;
}

// tau -= J(point)^T F, J from d's kinematics, in our DOF order.
void subtract_load(const PhysicsModel::Impl& M, PhysicsData::Impl& D, mjData* d, int frame, const Vec3& p,
                   const Vec3& F, VecX& tau) {
  const int nv = M.m_inv->nv;
  D.jacp.assign(static_cast<size_t>(3 * nv), 0.0);
  mjtNum point[3] = {p.x(), p.y(), p.z()};
  mj_jac(M.m_inv, d, D.jacp.data(), nullptr, point, M.frame_body[static_cast<size_t>(frame)]);
  for (size_t k = 0; k < M.dof_qvel.size(); ++k) {
    const int c = M.dof_qvel[k];
    tau[static_cast<Eigen::Index>(k)] -=
        D.jacp[static_cast<size_t>(c)] * F.x() + D.jacp[static_cast<size_t>(nv + c)] * F.y() +
        D.jacp[static_cast<size_t>(2 * nv + c)] * F.z();
  }
}

bool has_load(const HandLoad& load) { return load.mass != 0.0 || !load.force.isZero(0.0); }

// After an inverse dynamics on d: the load's force (into force_out) and its torques taken off tau.
void subtract_hand_load(const PhysicsModel::Impl& M, PhysicsData::Impl& D, mjData* d, const HandLoad& load, VecX& tau,
                        Vec3* force_out) {
  Vec3 F = Vec3::Zero();
  if (has_load(load)) {
    const int f = load_frame(M, load);
    F = load_force(M, d, f, load);
    subtract_load(M, D, d, f, load_point(M, d, f, load.point), F, tau);
  }
  if (force_out) *force_out = F;
}

// mj_inverse (MuJoCo 2.2) on the constraint-free model without what qfrc_inverse does not read:
// the composite inertias and the mass matrix's factor (mj_crb, mj_factorM), the bias forces
// (mj_rne without the acceleration) and the cameras and lights. The rest is mj_inverseSkip's
// own sequence of calls, so qfrc_inverse (and every quantity a load's force reads: the frames,
// the centres of mass, the velocities) is the same, bit for bit, in about three quarters of the time.
void inverse_without_mass_matrix(const mjModel* m, mjData* d) {
  if (m->ntendon > 0) {  // make_mjcf writes none; their velocities would need MuJoCo's sparse product
    mj_inverse(m, d);
    return;
  }
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_tendon(m, d);
  mj_transmission(m, d);
  mj_collision(m, d);       // none: the model has no constraints (it clears ncon)
  mj_makeConstraint(m, d);  // nor constraint rows (it clears nefc)
  mj_sensorPos(m, d);
  mju_mulMatVec(d->actuator_velocity, d->actuator_moment, d->qvel, m->nu, m->nv);
  mj_comVel(m, d);
  mj_passive(m, d);
  mj_sensorVel(m, d);
  mj_invConstraint(m, d);
  mj_rne(m, d, 1, d->qfrc_inverse);
  mj_sensorAcc(m, d);
  for (int i = 0; i < m->nv; i++)
    d->qfrc_inverse[i] += m->dof_armature[i] * d->qacc[i] - d->qfrc_passive[i] - d->qfrc_constraint[i];
}

// Inverse dynamics into d (m_inv) at (q, qd, qdd), the load subtracted; F returns the load's
// force. With mass_matrix, d's qM holds the mass matrix too (mj_inverse itself).
VecX inverse_into(const PhysicsModel::Impl& M, PhysicsData::Impl& D, mjData* d, const VecX& q, const VecX& qd,
                  const VecX& qdd, const HandLoad& load, Vec3* force_out = nullptr, bool mass_matrix = false) {
  set_state(M, d, q, &qd, &qdd);
  if (mass_matrix) mj_inverse(M.m_inv, d);
  else inverse_without_mass_matrix(M.m_inv, d);
  const int n = static_cast<int>(M.dof_qvel.size());
  VecX tau(n);
  for (int k = 0; k < n; ++k) tau[k] = d->qfrc_inverse[M.dof_qvel[static_cast<size_t>(k)]];
  subtract_hand_load(M, D, d, load, tau, force_out);
  return tau;
}

// The inverse dynamics at d's current state, after mj_step1 on d (model m): the same numbers,
// bit for bit, as inverse_into on a copy of that state with the constraint-free model, without
// computing the kinematics, the mass matrix and the bias forces again. mj_inverse (MuJoCo 2.2)
// sums the recursive Newton-Euler forces at the acceleration, the armature's, less the passive
// forces and the constraint forces, which the constraint-free model does not have; the
// position and velocity stages it would run first do not depend on the constraints. d's qacc is
// the acceleration asked for until mj_step2, which does not read it (the solver starts from
// qacc_warmstart).
VecX inverse_at_current(const PhysicsModel::Impl& M, PhysicsData::Impl& D, mjData* d, const VecX& qdd,
                        const HandLoad& load, Vec3* force_out) {
  const int nv = M.m->nv;
  const int n = static_cast<int>(M.dof_qvel.size());
  mju_zero(d->qacc, nv);
  for (int k = 0; k < n; ++k) d->qacc[M.dof_qvel[static_cast<size_t>(k)]] = qdd[k];
  D.rne.resize(static_cast<size_t>(nv));
  mj_rne(M.m, d, 1, D.rne.data());
  VecX tau(n);
  for (int k = 0; k < n; ++k) {
    const int c = M.dof_qvel[static_cast<size_t>(k)];
    tau[k] = D.rne[static_cast<size_t>(c)] + (M.m->dof_armature[c] * d->qacc[c] - d->qfrc_passive[c]);
  }
  subtract_hand_load(M, D, d, load, tau, force_out);
  return tau;
}

}  // namespace

// ---- model and data ---------------------------------------------------------------------

PhysicsModel::PhysicsModel(const Robot& robot, const Scene& scene, const MjcfOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& M = *impl_;
  M.robot = robot;
  M.xml = make_mjcf(robot, scene, options);
  static std::once_flag filter_installed;
  std::call_once(filter_installed, [] { mjcb_contactfilter = exact_contact_filter; });
  M.m = load_from_memory(M.xml);
  M.m_inv = mj_copyModel(nullptr, M.m);
  M.m_inv->opt.disableflags |= mjDSBL_CONSTRAINT;
  if (M.m->nu > 0)
    throw std::invalid_argument("physics: the model must have no actuators (MjcfOptions::actuators)");

  const KinematicModel& km = robot.model;
  const MjcfNames names = physics_detail::mjcf_names(robot, scene, options);
  for (int j = 0; j < km.num_frames(); ++j) {
    const int b = mj_name2id(M.m, mjOBJ_BODY, km.joint(j).name.c_str());
    if (b < 0) throw std::logic_error("physics: no MuJoCo body for frame " + km.joint(j).name);
    M.frame_body.push_back(b);
  }
  for (int k = 0; k < km.num_dof(); ++k) {
    const std::string& name = km.joint(km.frame_of_dof(k)).name;
    const int jid = mj_name2id(M.m, mjOBJ_JOINT, name.c_str());
    if (jid < 0) throw std::logic_error("physics: no MuJoCo joint " + name);
    M.dof_qpos.push_back(M.m->jnt_qposadr[jid]);
    M.dof_qvel.push_back(M.m->jnt_dofadr[jid]);
    M.dof_names.push_back(name);
  }
  if (M.m->nv != km.num_dof() || M.m->nq != km.num_dof())
    throw std::logic_error("physics: MuJoCo has " + std::to_string(M.m->nv) + " DOFs for " +
                           std::to_string(km.num_dof()));
  for (const std::string& g : names.link_geoms) M.link_geom.push_back(mj_name2id(M.m, mjOBJ_GEOM, g.c_str()));
  M.geom_label.resize(static_cast<size_t>(M.m->ngeom));
  for (int i = 0; i < M.m->ngeom; ++i) {
    const char* name = mj_id2name(M.m, mjOBJ_GEOM, i);
    M.geom_label[static_cast<size_t>(i)] = name ? name : "geom " + std::to_string(i);
  }
  M.geom_scene.assign(static_cast<size_t>(M.m->ngeom), false);
  for (size_t o = 0; o < names.obstacle_geoms.size(); ++o) {
    const int id = mj_name2id(M.m, mjOBJ_GEOM, names.obstacle_geoms[o].c_str());
    if (id >= 0) M.geom_scene[static_cast<size_t>(id)] = true;
    for (const MjcfNames::Piece& piece : names.obstacle_pieces[o]) {
      const int pid = mj_name2id(M.m, mjOBJ_GEOM, piece.geom.c_str());
      if (pid < 0) continue;
      M.geom_label[static_cast<size_t>(pid)] = names.obstacle_geoms[o];
      M.geom_scene[static_cast<size_t>(pid)] = true;
    }
  }
}

PhysicsModel::~PhysicsModel() = default;
PhysicsModel::PhysicsModel(PhysicsModel&&) noexcept = default;
PhysicsModel& PhysicsModel::operator=(PhysicsModel&&) noexcept = default;

const Robot& PhysicsModel::robot() const { return impl_->robot; }
const std::string& PhysicsModel::mjcf() const { return impl_->xml; }
int PhysicsModel::num_dof() const { return impl_->robot.model.num_dof(); }
double PhysicsModel::timestep() const { return impl_->m->opt.timestep; }
Vec3 PhysicsModel::gravity() const { return Vec3(impl_->m->opt.gravity[0], impl_->m->opt.gravity[1], impl_->m->opt.gravity[2]); }
double PhysicsModel::total_mass() const { return mj_getTotalmass(impl_->m); }
std::string PhysicsModel::geom_name(int geom) const {
  if (geom >= 0 && geom < static_cast<int>(impl_->geom_label.size())) return impl_->geom_label[static_cast<size_t>(geom)];
  return "geom " + std::to_string(geom);
}

PhysicsData::PhysicsData(const PhysicsModel& model) : impl_(std::make_unique<Impl>()) {
  impl_->model = &model.impl();
  impl_->d = mj_makeData(model.impl().m);
  // The replay's controller data is made by the first replay: a study's units never replay,
  // and each mj_makeData of the manikin costs about 4 ms (its 11 MB stack).
  impl_->kin = KinematicData(model.robot().model);
  if (!impl_->d) throw std::runtime_error("MuJoCo: cannot allocate the model's data");
}
PhysicsData::~PhysicsData() = default;
PhysicsData::PhysicsData(PhysicsData&&) noexcept = default;
PhysicsData& PhysicsData::operator=(PhysicsData&&) noexcept = default;

// ---- kinematics and inverse dynamics ----------------------------------------------------

std::vector<Frame> physics_frames(const PhysicsModel& model, PhysicsData& data, const VecX& q) {
  const PhysicsModel::Impl& M = model.impl();
  mjData* d = data.impl().d;
  set_state(M, d, q, nullptr, nullptr);
  mj_kinematics(M.m, d);
  std::vector<Frame> frames(M.frame_body.size());
  for (size_t j = 0; j < frames.size(); ++j) {
    const int b = M.frame_body[j];
    frames[j].p = Eigen::Map<const Vec3>(d->xpos + 3 * b);
    frames[j].R = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->xmat + 9 * b);
  }
  return frames;
}

VecX inverse_dynamics(const PhysicsModel& model, PhysicsData& data, const VecX& q, const VecX& qd, const VecX& qdd,
                      const HandLoad& load) {
  return inverse_into(model.impl(), data.impl(), data.impl().d, q, qd, qdd, load);
}

VecX gravity_torques(const PhysicsModel& model, PhysicsData& data, const VecX& q, const HandLoad& load) {
  const VecX zero = VecX::Zero(q.size());
  return inverse_dynamics(model, data, q, zero, zero, load);
}

VecX TorqueProfile::peak() const {
  VecX p = VecX::Zero(static_cast<Eigen::Index>(joints.size()));
  for (const VecX& t : torque) p = p.cwiseMax(t.cwiseAbs());
  return p;
}

TorqueProfile inverse_dynamics(const PhysicsModel& model, PhysicsData& data, const TimedTrajectory& trajectory,
                               const HandLoad& load) {
  TorqueProfile out;
  out.joints = model.impl().dof_names;
  out.time = trajectory.time;
  out.torque.reserve(trajectory.time.size());
  for (size_t i = 0; i < trajectory.time.size(); ++i)
    out.torque.push_back(inverse_dynamics(model, data, trajectory.q[i], trajectory.qd[i], trajectory.qdd[i], load));
  return out;
}

// ---- replay -----------------------------------------------------------------------------

ReplayResult replay(const PhysicsModel& model, PhysicsData& data, const TimedTrajectory& trajectory,
                    const ReplayOptions& options) {
  const PhysicsModel::Impl& M = model.impl();
  PhysicsData::Impl& D = data.impl();
  mjData* d = D.d;
  // The computed torque splits mj_step in two (mj_step1, the controller, mj_step2), which is
  // mj_step for MuJoCo's Euler and implicit integrators; RK4 has no split, so there (and for
  // the feed-forward control, which linearises at the reference) the controller computes its
  // own kinematics on scratch data.
  const bool split =
      options.control == ReplayOptions::Control::computed_torque && M.m->opt.integrator != mjINT_RK4;
  if (!split && !D.scratch) {
    D.scratch = mj_makeData(M.m);
    if (!D.scratch) throw std::runtime_error("MuJoCo: cannot allocate the replay's data");
  }
  mjData* s = D.scratch;
  const int n = static_cast<int>(M.dof_qvel.size());
  if (trajectory.num_dof() != n) throw std::invalid_argument("replay: the trajectory is for another robot");
  if (!(options.frequency > 0.0) || !(options.damping_ratio >= 0.0) || !(options.hold >= 0.0))
    throw std::invalid_argument("replay: frequency must be positive, damping ratio and hold not negative");
  const double h = M.m->opt.timestep;
  const double w = 2.0 * pi * options.frequency;
  const double kp = w * w, kd = 2.0 * options.damping_ratio * w;
  const int hand = load_frame(M, options.load);
  const bool loaded = has_load(options.load);
  const KinematicModel& km = M.robot.model;

  VecX q_ref, qd_ref, qdd_ref;
  trajectory.evaluate(0.0, q_ref, qd_ref, qdd_ref);
  mj_resetData(M.m, d);
  set_state(M, d, q_ref, nullptr, nullptr);
  mj_forward(M.m, d);

  ReplayResult r;
  r.link_bounds.assign(M.robot.links.size(), Eigen::AlignedBox3d());
  const double total = trajectory.duration + options.hold;
  const int steps = std::max(1, static_cast<int>(std::llround(total / h)));
  std::map<std::pair<std::string, std::string>, ReplayContact> contacts;  // by (part, obstacle)
  double sum_e2 = 0.0, sum_h2 = 0.0;
  VecX q(n), qd(n), e(n), ed(n), tau(n), last_q_ref;
  Vec3 hand_ref = Vec3::Zero();
  for (int step = 0; step <= steps; ++step) {
    const double t = step * h;
    trajectory.evaluate(std::min(t, trajectory.duration), q_ref, qd_ref, qdd_ref);
    for (int k = 0; k < n; ++k) {
      q[k] = d->qpos[M.dof_qpos[static_cast<size_t>(k)]];
      qd[k] = d->qvel[M.dof_qvel[static_cast<size_t>(k)]];
    }
    e = q_ref - q;
    ed = qd_ref - qd;
    // tracking: joints, and the hand (the load's point) by our forward kinematics
    r.max_joint_error = std::max(r.max_joint_error, e.cwiseAbs().maxCoeff());
    sum_e2 += e.squaredNorm();
    if (step == 0 || q_ref != last_q_ref) {  // unchanged while the hold keeps the last posture
      hand_ref = frame_pose(km, D.kin, q_ref, hand).apply(options.load.point);
      last_q_ref = q_ref;
    }
    Vec3 hand_at;
    if (options.link_bounds) {
      forward_kinematics(km, D.kin, q);
      grow_link_bounds(M.robot, D.kin, r.link_bounds);
      hand_at = D.kin.frames[static_cast<size_t>(hand)].apply(options.load.point);
    } else {
      hand_at = frame_pose(km, D.kin, q, hand).apply(options.load.point);
    }
    const double he = (hand_at - hand_ref).norm();
    r.max_hand_error = std::max(r.max_hand_error, he);
    sum_h2 += he * he;
    ++r.steps;
    if (step == steps) break;

    // the controller, at the current state
    Vec3 F = Vec3::Zero();
    if (options.control == ReplayOptions::Control::computed_torque) {
      const VecX a = qdd_ref + kp * e + kd * ed;
      if (split) {
        // mj_step's position and velocity stages, which the computed torque reads: it is the
        // inverse dynamics at this very state
        mj_step1(M.m, d);
        tau = inverse_at_current(M, D, d, a, options.load, &F);
      } else {
        tau = inverse_into(M, D, s, q, qd, a, options.load, &F);
      }
    } else {
      // load force at the current state (the reference acceleration), then the feed-forward
      // and the diagonal of M at the reference
      if (loaded) {
        set_state(M, s, q, &qd, &qdd_ref);
        mj_inverse(M.m_inv, s);
        F = load_force(M, s, hand, options.load);
      }
      HandLoad ref_load = options.load;
      if (loaded) {  // the same force, as a plain force at the reference
        ref_load.mass = 0.0;
        ref_load.force = F;
      }
      tau = inverse_into(M, D, s, q_ref, qd_ref, qdd_ref, ref_load, nullptr, true);  // and M's diagonal
      for (int k = 0; k < n; ++k) {
        const int c = M.dof_qvel[static_cast<size_t>(k)];
        tau[k] += s->qM[M.m_inv->dof_Madr[c]] * (kp * e[k] + kd * ed[k]);
      }
      if (loaded) {  // the scratch's kinematics back at the current posture, for xfrc_applied
        set_state(M, s, q, &qd, nullptr);
        mj_kinematics(M.m_inv, s);
      }
    }
    mju_zero(d->qfrc_applied, M.m->nv);
    for (int k = 0; k < n; ++k) d->qfrc_applied[M.dof_qvel[static_cast<size_t>(k)]] = tau[k];
    mju_zero(d->xfrc_applied, 6 * M.m->nbody);
    if (loaded) {
      // xfrc_applied acts at the body's centre of mass: the force, and its moment about it
      const int b = M.frame_body[static_cast<size_t>(hand)];
      const mjData* at = split ? d : s;  // the kinematics at the current posture
      const Vec3 p = load_point(M, at, hand, options.load.point);
      const Vec3 arm = p - Eigen::Map<const Vec3>(at->xipos + 3 * b);
      const Vec3 moment = arm.cross(F);
      for (int i = 0; i < 3; ++i) {
        d->xfrc_applied[6 * b + i] = F[i];
        d->xfrc_applied[6 * b + 3 + i] = moment[i];
      }
    }
    if (options.record) {
      r.time.push_back(t);
      r.q.push_back(q);
      r.qd.push_back(qd);
      r.torque.push_back(tau);
    }
    if (split) mj_step2(M.m, d);
    else mj_step(M.m, d);
    // contacts found at this step's posture
    for (int c = 0; c < d->ncon; ++c) {
      const mjContact& con = d->contact[c];
      // active contacts only: past the margin less the gap (a thin scene solid's surface)
      if (con.exclude != 0 || con.dist > con.includemargin) continue;
      int g1 = con.geom1, g2 = con.geom2;
      const bool world1 = M.geom_scene[static_cast<size_t>(g1)], world2 = M.geom_scene[static_cast<size_t>(g2)];
      if (world1 && world2) continue;
      if (world1) std::swap(g1, g2);  // g1 is the robot's
      const std::pair<std::string, std::string> key(model.geom_name(g1), model.geom_name(g2));
      auto it = contacts.find(key);
      if (it == contacts.end()) {
        ReplayContact rc;
        rc.robot_geom = key.first;
        rc.other_geom = key.second;
        rc.with_scene = world1 || world2;
        rc.first_time = t;
        it = contacts.emplace(key, rc).first;
      }
      ReplayContact& rc = it->second;
      if (rc.last_time != t || rc.steps == 0) ++rc.steps;
      rc.last_time = t;
      rc.max_penetration = std::max(rc.max_penetration, con.includemargin - con.dist);
    }
  }
  r.rms_joint_error = std::sqrt(sum_e2 / (static_cast<double>(r.steps) * std::max(1, n)));
  r.rms_hand_error = std::sqrt(sum_h2 / static_cast<double>(r.steps));
  for (auto& [key, rc] : contacts) r.contacts.push_back(rc);
  std::sort(r.contacts.begin(), r.contacts.end(),
            [](const ReplayContact& a, const ReplayContact& b) { return a.first_time < b.first_time; });
  for (int i = 0; i < mjNWARNING; ++i)
    if (d->warning[i].number > 0) r.warnings.push_back(warning_name(i));
  return r;
}

void grow_link_bounds(const Robot& robot, const KinematicData& kin, std::vector<Eigen::AlignedBox3d>& boxes) {
  if (boxes.size() != robot.links.size()) throw std::invalid_argument("link bounds: one box per link");
  for (size_t i = 0; i < robot.links.size(); ++i) {
    const LinkShape& l = robot.links[i];
    const Frame& f = l.frame >= 0 ? kin.frames[static_cast<size_t>(l.frame)] : robot.model.base_frame();
    Eigen::AlignedBox3d& box = boxes[i];
    switch (l.kind) {
      case LinkShape::Kind::capsule:
        for (const Vec3& end : {f.apply(l.a), f.apply(l.b)}) {
          box.extend(end - Vec3::Constant(l.radius));
          box.extend(end + Vec3::Constant(l.radius));
        }
        break;
      case LinkShape::Kind::sphere: {
        const Vec3 c = f.apply(l.a);
        box.extend(c - Vec3::Constant(l.radius));
        box.extend(c + Vec3::Constant(l.radius));
        break;
      }
      case LinkShape::Kind::box:
        for (int corner = 0; corner < 8; ++corner) {
          const Vec3 sign((corner & 1) ? 0.5 : -0.5, (corner & 2) ? 0.5 : -0.5, (corner & 4) ? 0.5 : -0.5);
          box.extend(f.apply(l.a + sign.cwiseProduct(l.size)));
        }
        break;
    }
  }
}

std::vector<Eigen::AlignedBox3d> swept_link_bounds(const Robot& robot, const std::vector<VecX>& postures,
                                                   double margin) {
  std::vector<Eigen::AlignedBox3d> boxes(robot.links.size());
  KinematicData kin(robot.model);
  for (const VecX& q : postures) {
    forward_kinematics(robot.model, kin, q);
    grow_link_bounds(robot, kin, boxes);
  }
  for (Eigen::AlignedBox3d& b : boxes)
    if (!b.isEmpty()) {
      b.min() -= Vec3::Constant(margin);
      b.max() += Vec3::Constant(margin);
    }
  return boxes;
}

}  // namespace manikin
