// The MJCF writer (MuJoCo 2.2): robot bodies, joints, inertials, geoms and sites; the scene as
// static geoms of the world body. Plain text: this file needs no MuJoCo header.
#include "manikin/physics.hpp"
#include "manikin/text.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "mjcf_names.hpp"

namespace manikin {

namespace physics_detail {

std::string num(double v) { return shortest_number(v); }  // also turns -0 into 0


std::string unique_name(std::string base, std::set<std::string>& used) {
  if (base.empty()) base = "unnamed";
  std::string name = base;
  for (int k = 2; !used.insert(name).second; ++k) name = base + "_" + std::to_string(k);
  return name;
}

bool cut_into_triangles(const Obstacle& o, const MjcfOptions& options) {
  return o.kind == Obstacle::Kind::mesh && !o.convex && options.mesh_collision == MjcfOptions::MeshCollision::triangles &&
         static_cast<int>(o.triangles.size()) <= options.max_triangle_pieces;
}

bool triangle_prism(const Obstacle& o, int k, double thickness, std::vector<Vec3>& v, std::vector<std::array<int, 3>>& f) {
  const auto& t = o.triangles[static_cast<size_t>(k)];
  const int nv = static_cast<int>(o.vertices.size());
  for (int i : t)
    if (i < 0 || i >= nv) return false;
  const Vec3& a = o.vertices[static_cast<size_t>(t[0])];
  const Vec3& b = o.vertices[static_cast<size_t>(t[1])];
  const Vec3& c = o.vertices[static_cast<size_t>(t[2])];
  const Vec3 n = (b - a).cross(c - a);
  const double size = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
  if (!(n.norm() > 1e-9 * size * size) || !(size > 0.0)) return false;  // no area: no solid
  const Vec3 h = 0.5 * thickness * n.normalized();
  v = {a - h, b - h, c - h, a + h, b + h, c + h};
  f = {{0, 2, 1}, {3, 4, 5}, {0, 1, 4}, {0, 4, 3}, {1, 2, 5}, {1, 5, 4}, {2, 0, 3}, {2, 3, 5}};
  return true;
}

MjcfNames mjcf_names(const Robot& robot, const Scene& scene, const MjcfOptions& options) {
  MjcfNames n;
  const KinematicModel& m = robot.model;
  std::set<std::string> bodies;
  for (int j = 0; j < m.num_frames(); ++j) bodies.insert(m.joint(j).name);
  n.base_body = unique_name("base", bodies);
  std::set<std::string> geoms;
  for (const LinkShape& l : robot.links) n.link_geoms.push_back(unique_name(l.name, geoms));
  std::set<std::string> meshes;
  for (const Obstacle& o : scene.obstacles) {
    n.obstacle_geoms.push_back(unique_name(o.name, geoms));
    // mesh assets have their own names (and files): from the obstacles alone, so that
    // mjcf_mesh_files finds the same ones without the robot
    const bool cut = cut_into_triangles(o, options);
    n.obstacle_meshes.push_back(o.kind == Obstacle::Kind::mesh && !cut ? unique_name(o.name, meshes) : "");
    n.obstacle_pieces.emplace_back();
    if (!cut) continue;
    std::vector<Vec3> v;
    std::vector<std::array<int, 3>> f;
    for (int k = 0; k < static_cast<int>(o.triangles.size()); ++k) {
      if (!triangle_prism(o, k, options.mesh_thickness, v, f)) continue;
      if (!options.pieces_near.empty()) {
        Eigen::AlignedBox3d bounds;
        for (const Vec3& p : v) bounds.extend(o.pose * p);
        bool near = false;
        for (const Eigen::AlignedBox3d& b : options.pieces_near) near = near || b.intersects(bounds);
        if (!near) continue;
      }
      const std::string piece = n.obstacle_geoms.back() + "/" + std::to_string(k);
      n.obstacle_pieces.back().push_back({k, unique_name(piece, geoms), unique_name(piece, meshes)});
    }
  }
  std::set<std::string> sites;
  auto add_site = [&](int frame) {
    if (frame < 0 || frame >= m.num_frames()) return;
    for (const auto& s : n.sites)
      if (s.first == frame) return;
    n.sites.emplace_back(frame, unique_name(m.joint(frame).name, sites));
  };
  add_site(m.end_effector());
  for (const char* f : {"r_hand", "l_hand", "eyes"}) add_site(m.frame_index(f));
  return n;
}

// The mesh an obstacle becomes: its triangles, or two copies a thickness apart along each
// axis in which its vertices are flat (MuJoCo's convex hull needs a volume).
bool mesh_for_mujoco(const Obstacle& o, double thickness, std::vector<Vec3>& v, std::vector<std::array<int, 3>>& f) {
  bool thickened = false;
  v = o.vertices;
  f.clear();
  const int nv = static_cast<int>(v.size());
  for (const auto& t : o.triangles)
    if (t[0] >= 0 && t[1] >= 0 && t[2] >= 0 && t[0] < nv && t[1] < nv && t[2] < nv) f.push_back(t);
  if (v.empty()) return false;
  Vec3 c = Vec3::Zero();
  for (const Vec3& p : v) c += p;
  c /= static_cast<double>(v.size());
  Mat3 cov = Mat3::Zero();
  for (const Vec3& p : v) cov += (p - c) * (p - c).transpose();
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(cov);  // eigenvalues ascending
  Vec3 extent;
  for (int k = 0; k < 3; ++k) {
    double lo = 0.0, hi = 0.0;
    for (const Vec3& p : v) {
      const double s = (p - c).dot(eig.eigenvectors().col(k));
      lo = std::min(lo, s);
      hi = std::max(hi, s);
    }
    extent[k] = hi - lo;
  }
  const double size = std::max(extent.maxCoeff(), thickness);
  for (int k = 0; k < 2; ++k) {
    if (extent[k] > 1e-6 * size) continue;
    const Vec3 shift = 0.5 * thickness * eig.eigenvectors().col(k);
    const int n = static_cast<int>(v.size());
    const size_t nf = f.size();
    for (int i = 0; i < n; ++i) {
      v.push_back(v[static_cast<size_t>(i)] + shift);
      v[static_cast<size_t>(i)] -= shift;
    }
    for (size_t i = 0; i < nf; ++i) {
      const auto t = f[i];
      f.push_back({t[0] + n, t[2] + n, t[1] + n});  // the other side faces the other way
    }
    thickened = true;
  }
  return thickened;
}

std::string mesh_file_name(const std::string& mesh_name) {
  std::string s;
  for (char c : mesh_name) s += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.') ? c : '_';
  return "meshes/" + s + ".stl";
}

}  // namespace physics_detail

using namespace physics_detail;

namespace {

std::string vec(const Vec3& v) { return num(v.x()) + " " + num(v.y()) + " " + num(v.z()); }

// MuJoCo's quaternion (w x y z) of a rotation matrix.
std::string quat(const Mat3& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1.0;
  return num(q.w()) + " " + num(q.x()) + " " + num(q.y()) + " " + num(q.z());
}

std::string pose_attributes(const Vec3& p, const Mat3& R) {
  std::string s;
  if (!p.isZero(0.0)) s += " pos=\"" + vec(p) + "\"";
  if (!R.isIdentity(0.0)) s += " quat=\"" + quat(R) + "\"";
  return s;
}

// The constant part Rot(x, alpha) Trans(x, d) Rot(z, theta) Trans(z, r) of an MDH row, with
// the model's cosines and sines of alpha (exact zeros at right angles).
void constant_part(const KinematicModel::Row& row, Vec3& p, Mat3& R) {
  const double ct = std::cos(row.theta), st = std::sin(row.theta);
  const double ca = row.ca, sa = row.sa;
  R << ct, -st, 0.0, ca * st, ca * ct, -sa, sa * st, sa * ct, ca;
  p = Vec3(row.d, -row.r * sa, row.r * ca);
}

struct BodyInertial {
  double mass = 0.0;
  Vec3 com = Vec3::Zero();
  Mat3 inertia = Mat3::Zero();
};

// The records of each frame added up (parallel-axis theorem about their joint centre of mass).
std::vector<BodyInertial> frame_inertials(const Robot& robot) {
  const int n = robot.model.num_frames();
  const std::vector<LinkInertia> fallback = robot.inertia.empty() ? solid_link_inertia(robot.links) : std::vector<LinkInertia>{};
  const std::vector<LinkInertia>& records = robot.inertia.empty() ? fallback : robot.inertia;
  std::vector<BodyInertial> out(static_cast<size_t>(n));
  for (const LinkInertia& li : records) {
    if (li.frame < 0 || li.frame >= n) throw std::invalid_argument("mass properties '" + li.name + "': no frame " + std::to_string(li.frame));
    if (!(li.mass >= 0.0)) throw std::invalid_argument("mass properties '" + li.name + "': negative mass");
    BodyInertial& b = out[static_cast<size_t>(li.frame)];
    b.com += li.mass * li.com;
    b.mass += li.mass;
  }
  for (BodyInertial& b : out)
    if (b.mass > 0.0) b.com /= b.mass;
  for (const LinkInertia& li : records) {
    BodyInertial& b = out[static_cast<size_t>(li.frame)];
    const Vec3 d = li.com - b.com;
    b.inertia += 0.5 * (li.inertia + li.inertia.transpose()) +
                 li.mass * (d.squaredNorm() * Mat3::Identity() - d * d.transpose());
  }
  return out;
}

class Writer {
 public:
  Writer(const Robot& robot, const Scene& scene, const MjcfOptions& options)
      : robot_(robot), scene_(scene), opt_(options), names_(mjcf_names(robot, scene, options)),
        inertials_(frame_inertials(robot)) {
    const int n = robot.model.num_frames();
    children_.resize(static_cast<size_t>(n));
    for (int j = 0; j < n; ++j) {
      const int a = robot.model.joint(j).antecedent;
      if (a < 0) roots_.push_back(j);
      else children_[static_cast<size_t>(a)].push_back(j);
    }
  }

  std::string write() {
    const KinematicModel& m = robot_.model;
    const std::string model_name = opt_.model_name.empty() ? robot_.name : opt_.model_name;
    o_ << "<mujoco model=\"" << xml_escape(model_name.empty() ? "manikin" : model_name) << "\">\n";
    o_ << "  <!-- Written by manikin (docs/physics.md). Every body is a frame of the robot's MDH\n"
          "       model: pos/quat the row's constant part Rot(x,alpha) Trans(x,d) Rot(z,theta)\n"
          "       Trans(z,r), a hinge (slide) along the body's z axis for a revolute (prismatic)\n"
          "       row. MuJoCo collides a mesh geom as its convex hull, where the planner (FCL)\n"
          "       keeps meshes non-convex; so a concave scene mesh is written as one thin prism\n"
          "       per triangle (unless convex_hull was chosen). -->\n";
    o_ << "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n";
    o_ << "  <option timestep=\"" << num(opt_.timestep) << "\" gravity=\"" << vec(opt_.gravity)
       << "\" integrator=\"" << xml_escape(opt_.integrator) << "\"/>\n";
    write_assets();
    o_ << "  <worldbody>\n";
    o_ << "    <light name=\"sun\" directional=\"true\" pos=\"0 0 5\" dir=\"0 0 -1\" diffuse=\"0.8 0.8 0.8\"/>\n";
    write_scene();
    const Frame& base = m.base_frame();
    o_ << "    <body name=\"" << xml_escape(names_.base_body) << "\"" << pose_attributes(base.p, base.R) << ">\n";
    for (int j : roots_) write_body(j, 3);
    o_ << "    </body>\n";
    o_ << "  </worldbody>\n";
    write_contact_excludes();
    write_actuators();
    write_keyframe();
    o_ << "</mujoco>\n";
    return o_.str();
  }

 private:
  static std::string pad(int depth) { return std::string(static_cast<size_t>(2 * depth), ' '); }

  void inline_mesh(const std::string& name, const std::vector<Vec3>& v, const std::vector<std::array<int, 3>>& f) {
    o_ << "    <mesh name=\"" << xml_escape(name) << "\" vertex=\"";
    for (size_t k = 0; k < v.size(); ++k) o_ << (k ? " " : "") << vec(v[k]);
    o_ << "\" face=\"";
    for (size_t k = 0; k < f.size(); ++k) o_ << (k ? " " : "") << f[k][0] << " " << f[k][1] << " " << f[k][2];
    o_ << "\"/>\n";
  }

  void write_assets() {
    bool any = false;
    const auto open = [&] {
      if (!any) o_ << "  <asset>\n";
      any = true;
    };
    for (size_t i = 0; i < scene_.obstacles.size(); ++i) {
      const Obstacle& ob = scene_.obstacles[i];
      if (ob.kind != Obstacle::Kind::mesh) continue;
      std::vector<Vec3> v;
      std::vector<std::array<int, 3>> f;
      for (const MjcfNames::Piece& piece : names_.obstacle_pieces[i]) {
        triangle_prism(ob, piece.triangle, opt_.mesh_thickness, v, f);
        open();
        inline_mesh(piece.mesh, v, f);
      }
      if (names_.obstacle_meshes[i].empty()) continue;
      mesh_for_mujoco(ob, opt_.mesh_thickness, v, f);
      if (v.size() < 4 || f.empty()) continue;  // nothing MuJoCo can collide with (see write_scene)
      open();
      if (opt_.mesh_files)
        o_ << "    <mesh name=\"" << xml_escape(names_.obstacle_meshes[i]) << "\" file=\""
           << xml_escape(mesh_file_name(names_.obstacle_meshes[i])) << "\"/>\n";
      else
        inline_mesh(names_.obstacle_meshes[i], v, f);
    }
    if (any) o_ << "  </asset>\n";
  }

  void write_scene() {
    // Static geoms: contype 2, conaffinity 1 (they meet the robot's 1 / 2, not each other).
    const std::string flags = " contype=\"2\" conaffinity=\"1\" rgba=\"0.6 0.62 0.66 1\"";
    for (size_t i = 0; i < scene_.obstacles.size(); ++i) {
      const Obstacle& ob = scene_.obstacles[i];
      const std::string name = " name=\"" + xml_escape(names_.obstacle_geoms[i]) + "\"";
      const std::string place = pose_attributes(ob.pose.translation(), ob.pose.linear());
      switch (ob.kind) {
        case Obstacle::Kind::box:
          o_ << "    <geom" << name << " type=\"box\" size=\"" << vec(0.5 * ob.size) << "\"" << place << flags << "/>\n";
          break;
        case Obstacle::Kind::sphere:
          o_ << "    <geom" << name << " type=\"sphere\" size=\"" << num(ob.radius) << "\"" << place << flags << "/>\n";
          break;
        case Obstacle::Kind::mesh: {
          if (!names_.obstacle_pieces[i].empty() || cut_into_triangles(ob, opt_)) {
            // one thin prism per triangle: MuJoCo meets the planner's surface, not its hull
            o_ << "    <!-- obstacle " << xml_escape(names_.obstacle_geoms[i]) << ": "
               << names_.obstacle_pieces[i].size() << " triangles, each a prism " << num(opt_.mesh_thickness)
               << " m thick (MuJoCo would fill the whole mesh to its convex hull) -->\n";
            for (const MjcfNames::Piece& piece : names_.obstacle_pieces[i])
              o_ << "    <geom name=\"" << xml_escape(piece.geom) << "\" type=\"mesh\" mesh=\"" << xml_escape(piece.mesh)
                 << "\"" << place << flags << thin_gap() << "/>\n";
            break;
          }
          std::vector<Vec3> v;
          std::vector<std::array<int, 3>> f;
          const bool thickened = mesh_for_mujoco(ob, opt_.mesh_thickness, v, f);
          if (v.size() < 4 || f.empty()) {
            o_ << "    <!-- obstacle " << xml_escape(names_.obstacle_geoms[i]) << ": no triangles, left out -->\n";
            break;
          }
          // MuJoCo moves a mesh geom's frame to the mesh's centre of mass and principal axes
          // (the mesh stays where it is) and collides it as its convex hull.
          o_ << "    <geom" << name << " type=\"mesh\" mesh=\"" << xml_escape(names_.obstacle_meshes[i]) << "\"" << place
             << flags << (thickened ? thin_gap() : std::string()) << "/>\n";
          break;
        }
      }
    }
  }

  // A thin solid centred on a surface (a triangle's prism, a flat mesh's slab): contacts count
  // only past the surface itself, not within the half thickness in front of it (MuJoCo's gap:
  // a contact is active when dist < margin - gap).
  std::string thin_gap() const { return " gap=\"" + num(0.5 * opt_.mesh_thickness) + "\""; }

  void write_body(int j, int depth) {
    const KinematicModel& m = robot_.model;
    const MdhJoint& J = m.joint(j);
    const KinematicModel::Row& row = m.rows()[static_cast<size_t>(j)];
    Vec3 p;
    Mat3 R;
    constant_part(row, p, R);
    const std::string in = pad(depth);
    o_ << in << "<body name=\"" << xml_escape(J.name) << "\"" << pose_attributes(p, R) << ">\n";
    const bool moving = J.type != JointType::fixed;
    write_inertial(j, moving, depth + 1);
    if (moving) {
      double lo = J.lower, hi = J.upper;
      if (!(hi > lo)) {  // MuJoCo wants lo < hi; a locked joint gets a range of 1e-9
        lo -= 0.5e-9;
        hi += 0.5e-9;
      }
      o_ << in << "  <joint name=\"" << xml_escape(J.name) << "\" type=\""
         << (J.type == JointType::revolute ? "hinge" : "slide") << "\" axis=\"0 0 1\" limited=\"true\" range=\""
         << num(lo) << " " << num(hi) << "\"";
      if (opt_.joint_damping > 0.0) o_ << " damping=\"" << num(opt_.joint_damping) << "\"";
      o_ << "/>\n";
      dfs_dofs_.push_back(m.dof_of_frame(j));
    }
    write_link_geoms(j, depth + 1);
    for (const auto& [frame, site] : names_.sites)
      if (frame == j) o_ << in << "  <site name=\"" << xml_escape(site) << "\" size=\"0.01\" rgba=\"0.9 0.2 0.2 1\"/>\n";
    for (int c : children_[static_cast<size_t>(j)]) write_body(c, depth + 1);
    o_ << in << "</body>\n";
  }

  void write_inertial(int j, bool moving, int depth) {
    BodyInertial b = inertials_[static_cast<size_t>(j)];
    if (b.mass <= 0.0 && !moving) return;  // a massless fixed body is allowed
    if (b.mass < opt_.min_mass) {
      b.mass = opt_.min_mass;
      b.com = Vec3::Zero();
      b.inertia.setZero();
    }
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(b.inertia);
    const double smallest = eig.eigenvalues().minCoeff();
    if (smallest < opt_.min_inertia) b.inertia += (opt_.min_inertia - std::min(0.0, smallest)) * Mat3::Identity();
    const Mat3& I = b.inertia;
    o_ << pad(depth) << "<inertial pos=\"" << vec(b.com) << "\" mass=\"" << num(b.mass) << "\" fullinertia=\""
       << num(I(0, 0)) << " " << num(I(1, 1)) << " " << num(I(2, 2)) << " " << num(I(0, 1)) << " " << num(I(0, 2))
       << " " << num(I(1, 2)) << "\"/>\n";
  }

  void write_link_geoms(int j, int depth) {
    // Robot geoms: contype 1, conaffinity 2 (the scene only) or 3 (also each other).
    const std::string flags = std::string(" contype=\"1\" conaffinity=\"") + (opt_.self_collision ? "3" : "2") +
                              "\" rgba=\"0.85 0.66 0.52 1\"";
    for (size_t i = 0; i < robot_.links.size(); ++i) {
      const LinkShape& l = robot_.links[i];
      if (l.frame != j) continue;
      const std::string name = pad(depth) + "<geom name=\"" + xml_escape(names_.link_geoms[i]) + "\"";
      switch (l.kind) {
        case LinkShape::Kind::capsule:
          if ((l.b - l.a).norm() > 1e-12)
            o_ << name << " type=\"capsule\" fromto=\"" << vec(l.a) << " " << vec(l.b) << "\" size=\"" << num(l.radius)
               << "\"" << flags << "/>\n";
          else
            o_ << name << " type=\"sphere\" pos=\"" << vec(l.a) << "\" size=\"" << num(l.radius) << "\"" << flags << "/>\n";
          break;
        case LinkShape::Kind::sphere:
          o_ << name << " type=\"sphere\" pos=\"" << vec(l.a) << "\" size=\"" << num(l.radius) << "\"" << flags << "/>\n";
          break;
        case LinkShape::Kind::box:
          o_ << name << " type=\"box\" pos=\"" << vec(l.a) << "\" size=\"" << vec(0.5 * l.size) << "\"" << flags << "/>\n";
          break;
      }
    }
  }

  void write_contact_excludes() {
    if (!opt_.self_collision) return;
    std::set<std::pair<int, int>> pairs;
    for (const auto& [a, b] : robot_.allowed_contacts) {
      if (a < 0 || b < 0 || a >= static_cast<int>(robot_.links.size()) || b >= static_cast<int>(robot_.links.size())) continue;
      const int fa = robot_.links[static_cast<size_t>(a)].frame, fb = robot_.links[static_cast<size_t>(b)].frame;
      if (fa != fb) pairs.emplace(std::min(fa, fb), std::max(fa, fb));
    }
    if (pairs.empty()) return;
    o_ << "  <contact>\n";
    for (const auto& [a, b] : pairs)
      o_ << "    <exclude body1=\"" << xml_escape(robot_.model.joint(a).name) << "\" body2=\""
         << xml_escape(robot_.model.joint(b).name) << "\"/>\n";
    o_ << "  </contact>\n";
  }

  void write_actuators() {
    if (!opt_.actuators || dfs_dofs_.empty()) return;
    const KinematicModel& m = robot_.model;
    o_ << "  <actuator>\n";
    for (int k : dfs_dofs_) {
      const MdhJoint& J = m.joint(m.frame_of_dof(k));
      o_ << "    <position name=\"" << xml_escape(J.name) << "\" joint=\"" << xml_escape(J.name) << "\" kp=\""
         << num(opt_.servo_kp) << "\" ctrllimited=\"true\" ctrlrange=\"" << num(J.lower) << " "
         << num(std::max(J.upper, J.lower + 1e-9)) << "\"/>\n";
    }
    o_ << "  </actuator>\n";
  }

  void write_keyframe() {
    if (opt_.keyframe.size() == 0) return;
    if (opt_.keyframe.size() != robot_.model.num_dof())
      throw std::invalid_argument("MJCF keyframe: " + std::to_string(opt_.keyframe.size()) + " values for " +
                                  std::to_string(robot_.model.num_dof()) + " joints");
    o_ << "  <keyframe>\n    <key name=\"start\" qpos=\"";
    for (size_t i = 0; i < dfs_dofs_.size(); ++i) o_ << (i ? " " : "") << num(opt_.keyframe[dfs_dofs_[i]]);
    o_ << "\"";
    if (opt_.actuators) {
      o_ << " ctrl=\"";
      for (size_t i = 0; i < dfs_dofs_.size(); ++i) o_ << (i ? " " : "") << num(opt_.keyframe[dfs_dofs_[i]]);
      o_ << "\"";
    }
    o_ << "/>\n  </keyframe>\n";
  }

  const Robot& robot_;
  const Scene& scene_;
  const MjcfOptions& opt_;
  MjcfNames names_;
  std::vector<BodyInertial> inertials_;
  std::vector<std::vector<int>> children_;
  std::vector<int> roots_;
  std::vector<int> dfs_dofs_;  // the DOFs in MuJoCo's order (the XML's depth-first order)
  std::ostringstream o_;
};

// Binary STL: 80-byte header, triangle count, per triangle the normal, three vertices (float32)
// and a 2-byte attribute, little endian.
std::string binary_stl(const std::vector<Vec3>& v, const std::vector<std::array<int, 3>>& f) {
  static_assert(std::endian::native == std::endian::little, "binary STL writer assumes a little-endian host");
  std::string out(80, '\0');
  const char header[] = "manikin scene mesh";
  std::memcpy(out.data(), header, sizeof header - 1);
  const auto put_u32 = [&](std::uint32_t x) { out.append(reinterpret_cast<const char*>(&x), 4); };
  const auto put_vec = [&](const Vec3& p) {
    for (int k = 0; k < 3; ++k) {
      const float x = static_cast<float>(p[k]);
      out.append(reinterpret_cast<const char*>(&x), 4);
    }
  };
  put_u32(static_cast<std::uint32_t>(f.size()));
  for (const auto& t : f) {
    const Vec3& a = v[static_cast<size_t>(t[0])];
    const Vec3& b = v[static_cast<size_t>(t[1])];
    const Vec3& c = v[static_cast<size_t>(t[2])];
    const Vec3 n = (b - a).cross(c - a);
    put_vec(n.norm() > 0 ? Vec3(n.normalized()) : Vec3::Zero());
    put_vec(a);
    put_vec(b);
    put_vec(c);
    out.append(2, '\0');
  }
  return out;
}

}  // namespace

bool written_as_triangles(const Obstacle& o, const MjcfOptions& options) { return cut_into_triangles(o, options); }

std::string make_mjcf(const Robot& robot, const Scene& scene, const MjcfOptions& options) {
  if (!(options.timestep > 0.0)) throw std::invalid_argument("MJCF: the timestep must be positive");
  return Writer(robot, scene, options).write();
}

std::vector<std::pair<std::string, std::string>> mjcf_mesh_files(const Scene& scene, const MjcfOptions& options) {
  const MjcfNames names = mjcf_names(Robot{}, scene, options);
  std::vector<std::pair<std::string, std::string>> files;
  for (size_t i = 0; i < scene.obstacles.size(); ++i) {
    const Obstacle& ob = scene.obstacles[i];
    if (ob.kind != Obstacle::Kind::mesh || names.obstacle_meshes[i].empty()) continue;
    std::vector<Vec3> v;
    std::vector<std::array<int, 3>> f;
    mesh_for_mujoco(ob, options.mesh_thickness, v, f);
    if (v.size() < 4 || f.empty()) continue;
    files.emplace_back(mesh_file_name(names.obstacle_meshes[i]), binary_stl(v, f));
  }
  return files;
}

}  // namespace manikin
