// URDF -> Robot (urdf.hpp). urdfdom parses the model; TinyXML (urdfdom's own XML parser, also
// from Debian) gives the lines and columns of the elements, which urdfdom does not keep, for
// the messages. The frame mapping is described in urdf.hpp and docs/urdf.md.
#include "manikin/urdf.hpp"

#include "manikin/input_file.hpp"
#include "manikin/mesh_file.hpp"
#include "manikin/text.hpp"
#include "yaml_reader.hpp"  // format_number

#include <Eigen/Eigenvalues>
#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>

namespace manikin {

int UrdfRobot::frame_of_link(const std::string& link) const {
  for (const auto& [name, frame] : link_frames)
    if (name == link) return frame;
  return -2;
}

namespace {

namespace fs = std::filesystem;
using yaml_io::format_number;
constexpr size_t kMaxUrdfLinks = 1000;

struct Location {
  int line = 0, column = 0;
};

// Where each <link> and <joint> starts, by name (TinyXML counts from 0).
struct Locations {
  std::map<std::string, Location> links, joints;
};

[[noreturn]] void fail(const std::string& file, Location at, const std::string& message) {
  throw InputError(file, at.line, at.column, message);
}

// Where the text stops being UTF-8 (npos: it is). TinyXML 2.6 (urdfdom's parser, Debian's)
// steps over a multi-byte sequence by its lead byte's length without checking that the bytes
// are there: a truncated sequence at the end made it read past the text (fuzz_urdf found it).
// So the text must be well-formed UTF-8 before either parser sees it.
size_t first_invalid_utf8(const std::string& text) {
  const auto* b = reinterpret_cast<const unsigned char*>(text.data());
  const size_t n = text.size();
  size_t i = 0;
  while (i < n) {
    const unsigned char c = b[i];
    size_t len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    if (len == 0 || (len > 1 && c < 0xC2) || c > 0xF4 || i + len > n) return i;
    for (size_t k = 1; k < len; ++k)
      if ((b[i + k] & 0xC0) != 0x80) return i;
    i += len;
  }
  return std::string::npos;
}

Locations locate_elements(const std::string& text, const std::string& file) {
  if (const size_t bad = first_invalid_utf8(text); bad != std::string::npos) {
    int line = 1, column = 1;
    for (size_t i = 0; i < bad; ++i) {
      if (text[i] == '\n') {
        ++line;
        column = 1;
      } else if ((static_cast<unsigned char>(text[i]) & 0xC0) != 0x80) {
        ++column;
      }
    }
    fail(file, {line, column}, "the text is not UTF-8 (a malformed byte sequence here): a URDF is XML in UTF-8");
  }
  TiXmlDocument doc;
  doc.Parse(text.c_str(), nullptr, TIXML_ENCODING_UTF8);
  if (doc.Error())
    fail(file, {doc.ErrorRow(), doc.ErrorCol()}, std::string("the XML does not parse: ") + doc.ErrorDesc());
  const TiXmlElement* robot = doc.RootElement();
  if (!robot || std::string(robot->Value()) != "robot")
    fail(file, robot ? Location{robot->Row(), robot->Column()} : Location{1, 1},
         "expected a URDF: the root element must be <robot>, got <" + std::string(robot ? robot->Value() : "") + ">");
  Locations loc;
  // child link -> (parent link, joint, where): a tree has one parent per link and no loop.
  // urdfdom refuses both too, but leaks the links of a loop (a cycle of its shared pointers),
  // so they are refused here first.
  std::map<std::string, std::pair<std::string, std::string>> parent_of;
  for (const TiXmlElement* e = robot->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const char* name = e->Attribute("name");
    if (!name) continue;
    const std::string kind = e->Value();
    if (kind == "link") loc.links.emplace(name, Location{e->Row(), e->Column()});
    if (kind == "joint") {
      loc.joints.emplace(name, Location{e->Row(), e->Column()});
      const TiXmlElement* pe = e->FirstChildElement("parent");
      const TiXmlElement* ce = e->FirstChildElement("child");
      const char* pl = pe ? pe->Attribute("link") : nullptr;
      const char* cl = ce ? ce->Attribute("link") : nullptr;
      if (pl && cl) {
        const auto [it, fresh] = parent_of.emplace(cl, std::make_pair(std::string(pl), std::string(name)));
        if (!fresh)
          fail(file, {e->Row(), e->Column()}, "link '" + printable(cl) + "' is the child of two joints ('" +
                                                  printable(it->second.second) + "' and '" + printable(name) +
                                                  "'): a URDF is a tree");
      }
    }
    // A kinematic tree is walked depth first: bound its size before urdfdom builds it.
    if (loc.links.size() > kMaxUrdfLinks || loc.joints.size() > kMaxUrdfLinks)
      fail(file, {e->Row(), e->Column()}, "the URDF has more than " + std::to_string(kMaxUrdfLinks) +
                                              " links or joints: not a robot a manikin scene holds");
  }
  for (const auto& [start, up] : parent_of) {
    std::string at = up.first;
    for (size_t steps = 0; steps <= parent_of.size(); ++steps) {
      if (at == start) {
        const Location where = loc.joints.count(up.second) ? loc.joints.at(up.second) : Location{};
        fail(file, where, "the joints form a loop through link '" + printable(start) + "': a URDF is a tree");
      }
      const auto it = parent_of.find(at);
      if (it == parent_of.end()) break;
      at = it->second.first;
    }
  }
  return loc;
}

// urdfdom reports through console_bridge; the messages are caught here (one parse at a time:
// console_bridge's handler is global) and the first error becomes the InputError's text.
class Capture : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) errors.push_back(text);
  }
  std::vector<std::string> errors;
};

urdf::ModelInterfaceSharedPtr parse_model(const std::string& text, const std::string& file, const Locations& loc) {
  static std::mutex mutex;
  const std::lock_guard<std::mutex> lock(mutex);
  Capture capture;
  console_bridge::useOutputHandler(&capture);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(text);
  } catch (const std::exception& e) {
    capture.errors.emplace_back(e.what());
  }
  console_bridge::restorePreviousOutputHandler();
  if (model) return model;
  std::string message = capture.errors.empty() ? "urdfdom could not read the model" : capture.errors.front();
  // Point at the link or joint the message names, when it names one.
  const auto named_in_message = [&]() -> Location {
    for (const auto* table : {&loc.joints, &loc.links})
      for (const auto& [name, where] : *table)
        if (message.find("[" + name + "]") != std::string::npos || message.find("'" + name + "'") != std::string::npos)
          return where;
    return {1, 1};
  };
  fail(file, named_in_message(), "urdfdom rejects the model: " + printable(message));
}

Pose to_pose(const urdf::Pose& p) {
  double x = 0, y = 0, z = 0, w = 1;
  p.rotation.getQuaternion(x, y, z, w);
  Pose T = Pose::Identity();
  T.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  T.translation() = Vec3(p.position.x, p.position.y, p.position.z);
  return T;
}

bool is_identity_rotation(const Mat3& R) { return (R - Mat3::Identity()).cwiseAbs().maxCoeff() < 1e-12; }

// A mesh's file name as URDF writes it: package://NAME/rest (searched as a folder NAME in the
// URDF's folder and its parents, and in MANIKIN_URDF_PACKAGE_PATH, colon-separated), file://
// an absolute path, or a path relative to the URDF.
std::string resolve_mesh(const std::string& name, const std::string& urdf_file) {
  const fs::path dir = fs::path(urdf_file).parent_path();
  const std::string package = "package://", file_scheme = "file://";
  if (name.rfind(file_scheme, 0) == 0) return name.substr(file_scheme.size());
  if (name.rfind(package, 0) == 0) {
    const std::string rest = name.substr(package.size());
    const size_t slash = rest.find('/');
    const std::string pkg = rest.substr(0, slash);
    const std::string inside = slash == std::string::npos ? std::string() : rest.substr(slash + 1);
    std::vector<fs::path> roots;
    if (const char* env = std::getenv("MANIKIN_URDF_PACKAGE_PATH")) {
      std::string s(env);
      size_t start = 0;
      while (start <= s.size()) {
        const size_t end = std::min(s.find(':', start), s.size());
        if (end > start) roots.emplace_back(s.substr(start, end - start));
        start = end + 1;
      }
    }
    for (fs::path p = fs::absolute(dir.empty() ? fs::path(".") : dir); !p.empty(); p = p.parent_path()) {
      roots.push_back(p);
      if (p == p.parent_path()) break;
    }
    for (const fs::path& r : roots) {
      if (r.filename() == pkg && fs::exists(r / inside)) return (r / inside).string();
      if (fs::exists(r / pkg / inside)) return (r / pkg / inside).string();
    }
    return (dir / pkg / inside).string();  // not found: the message names this path
  }
  const fs::path p(name);
  return p.is_absolute() || dir.empty() ? p.string() : (dir / p).string();
}

// The capsule along the principal axis of the points that contains them all (a, b, radius).
void enclosing_capsule(const std::vector<Vec3>& pts, Vec3& a, Vec3& b, double& radius) {
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Mat3 cov = Mat3::Zero();
  for (const Vec3& p : pts) cov += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(cov);
  const Vec3 u = eig.eigenvectors().col(2).normalized();  // the largest spread
  double r2 = 0.0;
  for (const Vec3& p : pts) {
    const Vec3 d = p - mean;
    r2 = std::max(r2, (d - d.dot(u) * u).squaredNorm());
  }
  radius = std::sqrt(r2);
  // The end points: each point within radius of the segment [s0, s1] along u.
  double s0 = std::numeric_limits<double>::infinity(), s1 = -s0;
  for (const Vec3& p : pts) {
    const Vec3 d = p - mean;
    const double t = d.dot(u);
    const double h = std::sqrt(std::max(0.0, r2 - (d - t * u).squaredNorm()));
    s0 = std::min(s0, t + h);
    s1 = std::max(s1, t - h);
  }
  if (s0 > s1) {  // short and wide: a sphere about the middle holds it
    const double mid = 0.5 * (s0 + s1);
    s0 = s1 = mid;
    double r = 0.0;
    for (const Vec3& p : pts) r = std::max(r, (p - (mean + mid * u)).norm());
    radius = r;
  }
  a = mean + s0 * u;
  b = mean + s1 * u;
}

class Builder {
 public:
  Builder(const urdf::ModelInterface& model, const std::string& file, const Locations& loc)
      : model_(model), file_(file), loc_(loc) {}

  UrdfRobot build(const UrdfOptions& options) {
    const urdf::LinkConstSharedPtr root = model_.getRoot();
    if (!root) fail(file_, {1, 1}, "the URDF has no root link");
    out_.root_link = root->name;
    out_.link_frames.emplace_back(root->name, -1);
    link_frame_[root->name] = -1;
    for (const auto& [name, j] : model_.joints_) used_.insert(name);
    add_link_geometry(*root, -1);
    walk(*root);

    Robot& robot = out_.robot;
    robot.name = model_.getName().empty() ? "urdf" : model_.getName();
    if (robot.name == "manikin") robot.name = "urdf:manikin";  // "manikin" is the virtual human's
    int ee = -1;
    if (!options.end_effector.empty()) {
      const auto it = link_frame_.find(options.end_effector);
      if (it == link_frame_.end()) {
        std::vector<std::string> names;
        for (const auto& [n, f] : out_.link_frames)
          if (f >= 0) names.push_back(n);  // the root does not move: no end effector
        throw InputError(file_, 0, 0, "no link '" + printable(options.end_effector) + "' for the end effector" +
                                          suggestion(options.end_effector, names));
      }
      if (it->second < 0) throw InputError(file_, 0, 0, "the end effector '" + printable(options.end_effector) +
                                                             "' is the root link, which does not move");
      ee = it->second;
    } else {
      std::vector<std::string> leaves;
      for (const auto& [name, link] : model_.links_)
        if (link->child_joints.empty() && link->name != root->name) leaves.push_back(name);
      if (leaves.size() != 1 && !options.require_end_effector) {
        ee = -1;
      } else if (leaves.size() != 1) {
        std::string list;
        for (const auto& l : leaves) list += (list.empty() ? "" : ", ") + l;
        throw InputError(file_, 0, 0, "the URDF has " + std::to_string(leaves.size()) +
                                          " leaf links (" + list + "): say which is the end effector");
      } else {
        ee = link_frame_.at(leaves.front());
      }
    }
    if (std::none_of(rows_.begin(), rows_.end(), [](const MdhJoint& J) { return J.type != JointType::fixed; }))
      throw InputError(file_, 0, 0, "the URDF has no moving joint (revolute, continuous or prismatic)");
    try {
      robot.model = KinematicModel(rows_, options.base, ee);
    } catch (const std::invalid_argument& e) {
      throw InputError(file_, 0, 0, std::string("cannot build the kinematic model: ") + e.what());
    }
    robot.links = shapes_;
    allow_adjacent_contacts();
    robot.inertia = inertia_.empty() ? solid_link_inertia(robot.links) : inertia_;
    robot.neutral = VecX::Zero(robot.model.num_dof());
    for (int k = 0; k < robot.model.num_dof(); ++k)
      robot.neutral[k] = std::clamp(0.0, robot.model.lower_limits()[k], robot.model.upper_limits()[k]);
    robot.planar = false;
    return std::move(out_);
  }

 private:
  Location at_link(const std::string& n) const {
    const auto it = loc_.links.find(n);
    return it == loc_.links.end() ? Location{} : it->second;
  }
  Location at_joint(const std::string& n) const {
    const auto it = loc_.joints.find(n);
    return it == loc_.joints.end() ? Location{} : it->second;
  }

  std::string unique(const std::string& base) {
    std::string n = base;
    for (int k = 2; used_.count(n); ++k) n = base + "." + std::to_string(k);
    used_.insert(n);
    return n;
  }

  // Appends one row of these constant parameters after frame `parent`; returns its frame.
  int add_row(const MdhParameters& p, std::string name, int parent, JointType type, double lower = -pi,
              double upper = pi) {
    MdhJoint J;
    J.name = std::move(name);
    J.antecedent = parent;
    J.type = type;
    J.alpha = p.alpha;
    J.d = p.d;
    J.theta = p.theta;
    J.r = p.r;
    J.lower = lower;
    J.upper = upper;
    rows_.push_back(J);
    return static_cast<int>(rows_.size()) - 1;
  }

  // Fixed rows whose product is T after frame `parent`; the last one is called `name`.
  int add_fixed(const Pose& T, int parent, const std::string& name, const std::string& aux) {
    const std::vector<MdhParameters> p = mdh_decompose(T);
    for (size_t i = 0; i < p.size(); ++i)
      parent = add_row(p[i], i + 1 == p.size() ? name : unique(aux), parent, JointType::fixed);
    return parent;
  }

  void walk(const urdf::Link& link) {
    for (const urdf::JointSharedPtr& jp : link.child_joints) {
      const urdf::Joint& j = *jp;
      const urdf::LinkConstSharedPtr child = model_.getLink(j.child_link_name);
      if (!child) fail(file_, at_joint(j.name), "joint '" + j.name + "' names a child link that does not exist");
      const int parent = link_frame_.at(link.name);
      const Pose origin = to_pose(j.parent_to_joint_origin_transform);
      // The link's frame keeps the link's name unless a joint has it already.
      const std::string link_name = unique(model_.joints_.count(child->name) ? child->name + ".link" : child->name);
      if (j.mimic)
        fail(file_, at_joint(j.name), "joint '" + j.name + "' mimics '" + j.mimic->joint_name +
                                          "': mimic joints are not supported (make it fixed, or a joint of its own)");
      int frame = -1;
      switch (j.type) {
        case urdf::Joint::FIXED:
          frame = add_fixed(origin, parent, link_name, child->name + ".origin");
          break;
        case urdf::Joint::REVOLUTE:
        case urdf::Joint::CONTINUOUS:
        case urdf::Joint::PRISMATIC:
          frame = add_moving(j, origin, parent, link_name);
          break;
        case urdf::Joint::FLOATING:
        case urdf::Joint::PLANAR:
          fail(file_, at_joint(j.name), "joint '" + j.name + "' is " +
                                            (j.type == urdf::Joint::FLOATING ? "floating" : "planar") +
                                            ": only revolute, continuous, prismatic and fixed joints make a manikin model "
                                            "(place a free base with the scenario's robot.base)");
        default:
          fail(file_, at_joint(j.name), "joint '" + j.name + "' has an unknown type");
      }
      link_frame_[child->name] = frame;
      out_.link_frames.emplace_back(child->name, frame);
      parent_link_[child->name] = link.name;
      joint_fixed_[child->name] = j.type == urdf::Joint::FIXED;
      add_link_geometry(*child, frame);
      walk(*child);
    }
  }

  int add_moving(const urdf::Joint& j, const Pose& origin, int parent, const std::string& link_name) {
    Vec3 axis(j.axis.x, j.axis.y, j.axis.z);
    if (!(axis.norm() > 1e-9)) fail(file_, at_joint(j.name), "joint '" + j.name + "' has a zero axis");
    axis.normalize();
    // The joint's frame: z along the axis; x the joint origin's x made perpendicular to it
    // (its y when x is the axis), so that an axis along z keeps the origin's own axes.
    Vec3 x = Vec3::UnitX() - axis.x() * axis;
    if (x.norm() < 0.1) x = Vec3::UnitY() - axis.y() * axis;
    x.normalize();
    Mat3 RB;
    RB.col(0) = x;
    RB.col(1) = axis.cross(x);
    RB.col(2) = axis;
    Pose fixed = origin;
    fixed.linear() = origin.linear() * RB;
    const std::vector<MdhParameters> p = mdh_decompose(fixed);
    for (size_t i = 0; i + 1 < p.size(); ++i) parent = add_row(p[i], unique(j.name + ".origin"), parent, JointType::fixed);
    const JointType type = j.type == urdf::Joint::PRISMATIC ? JointType::prismatic : JointType::revolute;
    double lower = -pi, upper = pi;  // a continuous joint's
    if (j.type != urdf::Joint::CONTINUOUS) {
      if (!j.limits) fail(file_, at_joint(j.name), "joint '" + j.name + "' needs a <limit lower=... upper=...>");
      lower = j.limits->lower;
      upper = j.limits->upper;
      if (!(upper >= lower) || !std::isfinite(lower) || !std::isfinite(upper))
        fail(file_, at_joint(j.name), "joint '" + j.name + "' has limits [" + format_number(lower) + ", " +
                                          format_number(upper) + "]: expected lower <= upper");
      if (type == JointType::revolute && upper - lower > 4 * pi + 0.01)
        fail(file_, at_joint(j.name), "joint '" + j.name + "' turns more than two full turns between its limits");
    }
    // The degree of freedom keeps the URDF's joint name.
    const int joint_frame = add_row(p.back(), j.name, parent, type, lower, upper);
    // The child link's frame: the joint's turned back by RB^T (the link turns about the axis).
    Pose back = Pose::Identity();
    back.linear() = RB.transpose();
    return add_fixed(back, joint_frame, link_name, link_name + ".align");
  }

  // A mesh's vertices in the link's frame (URDF's scale per axis applied); `mesh` is the file read.
  std::vector<Vec3> mesh_points(const urdf::Link& link, const urdf::Mesh& me, const Pose& T, Obstacle& mesh) const {
    const std::string path = resolve_mesh(me.filename, file_);
    try {
      mesh = load_mesh_file(path, link.name);
    } catch (const InputError& e) {
      fail(file_, at_link(link.name), "link '" + link.name + "': mesh '" + printable(me.filename) + "': " + e.what());
    }
    std::vector<Vec3> pts;
    pts.reserve(mesh.vertices.size());
    const Vec3 scale(me.scale.x, me.scale.y, me.scale.z);
    for (const Vec3& v : mesh.vertices) pts.push_back(T * Vec3((mesh.pose * v).cwiseProduct(scale)));
    if (pts.empty()) fail(file_, at_link(link.name), "link '" + link.name + "': mesh '" + printable(me.filename) + "' has no vertices");
    return pts;
  }

  void add_base_obstacle(const urdf::Link& link, const std::string& name, const Pose& T, const urdf::Geometry& g) {
    try {
      switch (g.type) {
        case urdf::Geometry::SPHERE:
          out_.base_obstacles.push_back(make_sphere(name, T.translation(), static_cast<const urdf::Sphere&>(g).radius));
          break;
        case urdf::Geometry::BOX: {
          const auto& bx = static_cast<const urdf::Box&>(g);
          out_.base_obstacles.push_back(make_box(name, T.translation(), Vec3(bx.dim.x, bx.dim.y, bx.dim.z), T.linear()));
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto& cy = static_cast<const urdf::Cylinder&>(g);
          out_.base_obstacles.push_back(make_cylinder(name, T.translation(), cy.radius, cy.length, T.linear().col(2)));
          break;
        }
        case urdf::Geometry::MESH: {
          Obstacle mesh;
          std::vector<Vec3> pts = mesh_points(link, static_cast<const urdf::Mesh&>(g), T, mesh);
          out_.base_obstacles.push_back(make_mesh(name, std::move(pts), mesh.triangles));
          break;
        }
      }
    } catch (const std::invalid_argument& e) {
      fail(file_, at_link(link.name), "link '" + link.name + "': " + e.what());
    }
  }

  void add_link_geometry(const urdf::Link& link, int frame) {
    std::vector<std::pair<Pose, urdf::GeometrySharedPtr>> parts;
    for (const auto& c : link.collision_array)
      if (c && c->geometry) parts.emplace_back(to_pose(c->origin), c->geometry);
    if (parts.empty())
      for (const auto& v : link.visual_array)
        if (v && v->geometry) parts.emplace_back(to_pose(v->origin), v->geometry);
    int k = 0;
    for (const auto& part : parts) {
      const Pose& T = part.first;  // not a structured binding: the lambda below captures it (clang 14)
      const urdf::GeometrySharedPtr& g = part.second;
      ++k;
      if (frame < 0) {  // the root link does not move: its solids are obstacles of the scene's kind
        add_base_obstacle(link, parts.size() == 1 ? link.name : link.name + "." + std::to_string(k), T, *g);
        continue;
      }
      LinkShape s;
      s.name = parts.size() == 1 ? link.name : link.name + "." + std::to_string(k);
      s.frame = frame;
      // A frame of the shape's own when a box is turned within the link.
      const auto own_frame = [&]() {
        if (is_identity_rotation(T.linear())) return frame;
        return add_fixed(T, frame, unique(link.name + ".collision" + std::to_string(k)), link.name + ".collision.origin");
      };
      switch (g->type) {
        case urdf::Geometry::SPHERE: {
          const auto& sp = static_cast<const urdf::Sphere&>(*g);
          s.kind = LinkShape::Kind::sphere;
          s.a = T.translation();
          s.radius = sp.radius;
          break;
        }
        case urdf::Geometry::BOX: {
          const auto& bx = static_cast<const urdf::Box&>(*g);
          s.kind = LinkShape::Kind::box;
          s.size = Vec3(bx.dim.x, bx.dim.y, bx.dim.z);
          s.frame = own_frame();
          s.a = s.frame == frame ? Vec3(T.translation()) : Vec3::Zero();
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto& cy = static_cast<const urdf::Cylinder&>(*g);
          const double r = cy.radius, l = cy.length;
          const double capsule = pi * r * r * l + 4.0 / 3.0 * pi * r * r * r, box = 4.0 * r * r * l;
          if (capsule <= box) {
            s.kind = LinkShape::Kind::capsule;
            s.a = T * Vec3(0, 0, -0.5 * l);
            s.b = T * Vec3(0, 0, 0.5 * l);
            s.radius = r;
            out_.notes.push_back(link.name + ": cylinder r " + format_number(r) + " m, l " + format_number(l) +
                                 " m as the capsule that contains it");
          } else {
            s.kind = LinkShape::Kind::box;
            s.size = Vec3(2 * r, 2 * r, l);
            s.frame = own_frame();
            s.a = s.frame == frame ? Vec3(T.translation()) : Vec3::Zero();
            out_.notes.push_back(link.name + ": cylinder r " + format_number(r) + " m, l " + format_number(l) +
                                 " m as the box that contains it");
          }
          break;
        }
        case urdf::Geometry::MESH: {
          const auto& me = static_cast<const urdf::Mesh&>(*g);
          Obstacle mesh;
          const std::vector<Vec3> pts = mesh_points(link, me, T, mesh);
          s.kind = LinkShape::Kind::capsule;
          enclosing_capsule(pts, s.a, s.b, s.radius);
          out_.notes.push_back(link.name + ": mesh " + fs::path(me.filename).filename().string() + " (" +
                               std::to_string(mesh.triangles.size()) + " triangles) as a capsule of radius " +
                               format_number(s.radius) + " m, length " + format_number((s.b - s.a).norm()) + " m");
          break;
        }
      }
      if (s.kind != LinkShape::Kind::box && !(s.radius > 0.0)) continue;  // a zero-size shape collides with nothing
      if (s.kind == LinkShape::Kind::box && !(s.size.minCoeff() > 0.0)) continue;
      shape_link_.push_back(link.name);
      shapes_.push_back(s);
    }
    if (link.inertial && link.inertial->mass > 0.0) {
      const urdf::Inertial& in = *link.inertial;
      const Pose T = to_pose(in.origin);
      Mat3 I;
      I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      LinkInertia li;
      li.name = link.name;
      li.frame = frame;
      li.mass = in.mass;
      li.com = T.translation();
      li.inertia = T.linear() * I * T.linear().transpose();
      if (frame >= 0) inertia_.push_back(li);  // the root link does not move
    }
  }

  // The body a link belongs to: links joined by fixed joints are one rigid body.
  std::string body_of(std::string link) const {
    for (auto it = joint_fixed_.find(link); it != joint_fixed_.end() && it->second; it = joint_fixed_.find(link))
      link = parent_link_.at(link);
    return link;
  }

  // Shapes of one rigid body, or of two bodies joined by a joint, may touch (they share it).
  void allow_adjacent_contacts() {
    const size_t n = shapes_.size();
    for (size_t a = 0; a < n; ++a)
      for (size_t b = a + 1; b < n; ++b) {
        const std::string ba = body_of(shape_link_[a]), bb = body_of(shape_link_[b]);
        const auto parent_body = [&](const std::string& body) {
          const auto it = parent_link_.find(body);
          return it == parent_link_.end() ? std::string() : body_of(it->second);
        };
        if (ba == bb || parent_body(ba) == bb || parent_body(bb) == ba)
          out_.robot.allowed_contacts.emplace_back(static_cast<int>(a), static_cast<int>(b));
      }
  }

  const urdf::ModelInterface& model_;
  std::string file_;
  const Locations& loc_;
  UrdfRobot out_;
  std::vector<MdhJoint> rows_;
  std::vector<LinkShape> shapes_;
  std::vector<std::string> shape_link_;
  std::vector<LinkInertia> inertia_;
  std::map<std::string, int> link_frame_;
  std::map<std::string, std::string> parent_link_;
  std::map<std::string, bool> joint_fixed_;
  std::set<std::string> used_;
};

}  // namespace

UrdfRobot parse_urdf(const std::string& text, const std::string& file, const UrdfOptions& options) {
  if (text.find('\0') != std::string::npos) fail(file, {1, 1}, "the URDF holds a NUL byte: not an XML text");
  const Locations loc = locate_elements(text, file);
  const urdf::ModelInterfaceSharedPtr model = parse_model(text, file, loc);
  Builder b(*model, file, loc);
  return b.build(options);
}

std::vector<Obstacle> robot_obstacles(const UrdfRobot& urdf, const VecX& q, const std::string& prefix) {
  const KinematicModel& model = urdf.robot.model;
  if (q.size() != model.num_dof())
    throw std::invalid_argument("robot_obstacles: " + std::to_string(q.size()) + " joint values for " +
                                std::to_string(model.num_dof()) + " joints");
  if (!model.within_limits(q)) throw std::invalid_argument("robot_obstacles: the posture is outside the joint limits");
  KinematicData data(model);
  forward_kinematics(model, data, q);
  std::vector<Obstacle> out;
  const Pose& base = model.base();
  for (const Obstacle& o : urdf.base_obstacles) {
    Obstacle placed = o;
    placed.name = prefix + o.name;
    placed.pose = base * o.pose;
    out.push_back(std::move(placed));
  }
  for (const LinkShape& s : urdf.robot.links) {
    const Frame& F = data.frames[static_cast<size_t>(s.frame)];
    const std::string name = prefix + s.name;
    switch (s.kind) {
      case LinkShape::Kind::sphere:
        out.push_back(make_sphere(name, F.p + F.R * s.a, s.radius));
        break;
      case LinkShape::Kind::box:
        out.push_back(make_box(name, F.p + F.R * s.a, s.size, F.R));
        break;
      case LinkShape::Kind::capsule: {
        const Vec3 a = F.p + F.R * s.a, b = F.p + F.R * s.b;
        const double length = (b - a).norm();
        if (length < 1e-9)
          out.push_back(make_sphere(name, a, s.radius));
        else
          out.push_back(make_capsule(name, 0.5 * (a + b), s.radius, length, (b - a) / length));
        break;
      }
    }
  }
  return out;
}

UrdfRobot load_urdf(const std::string& path, const UrdfOptions& options) {
  const std::string text = read_input_file(path, "URDF file", input_limit("URDF_BYTES", kMaxUrdfBytes), "URDF_BYTES");
  return parse_urdf(text, path, options);
}

}  // namespace manikin
