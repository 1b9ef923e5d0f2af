// One posture in perspective, as SVG (render_perspective_svg): the scene's obstacles as their
// triangles, flat-shaded by a fixed light, the body's capsules as shaded round-capped strokes,
// everything painted far to near (painter's order by the depth of each piece's centre); the
// targets as crosses on top.
//
// The camera (documented in render.hpp): from the look-at point, the centre of the body and
// the targets, it stands `azimuth_deg` from the body's front towards its right and
// `elevation_deg` above the horizontal (the front-right-above view of a person facing +x is a
// camera at +x, -y, +z of the body), at the distance that fits the body and the targets into
// the field of view (obstacles may run out of the picture). An obstacle that hides part of
// the body from the camera (a ray from the camera to a point on a capsule's axis meets one of
// its triangles first) is drawn whole, translucent, over the body, so that the body shows
// through a cupboard it reaches into; back faces of convex obstacles are culled. Triangles
// and strokes are clipped at a near plane in front of the camera, so a huge floor or wall
// still draws correctly.
#include "manikin/render.hpp"

#include "manikin/kinematics.hpp"
#include "manikin/robot.hpp"
#include "manikin/scene.hpp"

#include "svg_internal.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace manikin {
namespace {

using namespace svg_internal;

constexpr Rgb kObstacleBase{0.86, 0.88, 0.91};
constexpr double kAmbient = 0.45;  // flat shading: ambient + (1 - ambient) |n . light|

struct Camera {
  Vec3 c, r, u, w;  // position; right, up, forward (unit)
  double f = 1.0;   // focal length (px)
  double cx = 0.0, cy = 0.0;
  double near = 0.01;
  Vec3 cam(const Vec3& p) const {
    const Vec3 d = p - c;
    return {d.dot(r), d.dot(u), d.dot(w)};
  }
  Vec2 project(const Vec3& pc) const { return {cx + f * pc.x() / pc.z(), cy - f * pc.y() / pc.z()}; }
};

// One thing to paint, with the depth of its centre (larger: farther).
struct Piece {
  double depth;
  size_t order;  // ties: the order pieces were made in, so the output is deterministic
  std::string svg;
};

// A polygon in camera coordinates clipped to z >= near (Sutherland-Hodgman, one plane).
std::vector<Vec3> clip_near(const std::vector<Vec3>& poly, double near) {
  std::vector<Vec3> out;
  for (size_t i = 0; i < poly.size(); ++i) {
    const Vec3& a = poly[i];
    const Vec3& b = poly[(i + 1) % poly.size()];
    const bool ain = a.z() >= near, bin = b.z() >= near;
    if (ain) out.push_back(a);
    if (ain != bin) {
      const double t = (near - a.z()) / (b.z() - a.z());
      out.push_back(a + t * (b - a));
    }
  }
  return out;
}

// A segment in camera coordinates clipped to z >= near; false when nothing is left.
bool clip_segment(Vec3& a, Vec3& b, double near) {
  if (a.z() < near && b.z() < near) return false;
  if (a.z() < near) a = a + (near - a.z()) / (b.z() - a.z()) * (b - a);
  else if (b.z() < near) b = b + (near - b.z()) / (a.z() - b.z()) * (a - b);
  return true;
}

std::string polygon_points(const std::vector<Vec2>& pts) { return points_attr(pts); }

// The body's pieces at posture frames: capsules, spheres and boxes of its links.
struct BodyShapes {
  struct Capsule {
    Vec3 a, b;
    double r;
  };
  std::vector<Capsule> capsules;                 // spheres are capsules with a == b
  std::vector<std::array<Vec3, 8>> boxes;        // corners, bit k of the index: + side of axis k
};

BodyShapes body_shapes(const Robot& robot, const std::vector<Frame>& frames) {
  BodyShapes s;
  for (const LinkShape& L : robot.links) {
    if (L.frame < 0 || L.frame >= static_cast<int>(frames.size())) continue;
    const Frame& F = frames[L.frame];
    switch (L.kind) {
      case LinkShape::Kind::capsule: s.capsules.push_back({F.apply(L.a), F.apply(L.b), L.radius}); break;
      case LinkShape::Kind::sphere: s.capsules.push_back({F.apply(L.a), F.apply(L.a), L.radius}); break;
      case LinkShape::Kind::box: {
        std::array<Vec3, 8> c;
        for (int k = 0; k < 8; ++k)
          c[k] = F.apply(L.a + 0.5 * Vec3((k & 1) ? L.size.x() : -L.size.x(), (k & 2) ? L.size.y() : -L.size.y(),
                                          (k & 4) ? L.size.z() : -L.size.z()));
        s.boxes.push_back(c);
        break;
      }
    }
  }
  return s;
}

// The 12 triangles of a box from its corners (bit k of a corner's index: + side of axis k).
std::vector<std::array<int, 3>> box_triangles() {
  return {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
          {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
}

// Flat shade of a face with normal n (either side) under the light.
Rgb shade(const Rgb& base, const Vec3& n, const Vec3& light) {
  const double k = kAmbient + (1.0 - kAmbient) * std::abs(n.normalized().dot(light));
  return {base.r * k, base.g * k, base.b * k};
}

}  // namespace

std::string render_perspective_svg(const CollisionModel& world, const VecX& q, const PerspectiveOptions& options) {
  const Robot& robot = world.robot();
  const KinematicModel& model = robot.model;
  const double W = std::max(options.width_px, 160.0), H = std::max(options.height_px, 120.0);

  // The posture: q when it fits the robot, else its neutral posture, else zero.
  VecX posture = q;
  if (posture.size() != model.num_dof() || !posture.allFinite())
    posture = robot.neutral.size() == model.num_dof() && robot.neutral.allFinite() ? robot.neutral
                                                                                    : VecX::Zero(model.num_dof());
  KinematicData kin(model);
  forward_kinematics(model, kin, posture);
  const BodyShapes body = body_shapes(robot, kin.frames);

  std::vector<SvgTarget> targets;
  for (const SvgTarget& t : options.targets)
    if (finite(t.point)) targets.push_back(t);

  // What the camera looks at and fits into the picture: the body and the targets.
  Box3 focus;
  add_posture(focus, robot, kin.frames);
  for (const SvgTarget& t : targets) focus.add(t.point, std::isfinite(t.tolerance) ? std::max(t.tolerance, 0.0) : 0.0);
  if (focus.empty()) focus.add(model.base().translation(), 0.3);
  if (focus.empty()) focus.add(Vec3::Zero(), 0.3);
  const Vec3 look = 0.5 * (focus.lo + focus.hi);

  struct ObstacleMesh {
    const Obstacle* o;
    std::vector<Vec3> v;
    std::vector<std::array<int, 3>> t;
    Vec3 centre = Vec3::Zero();
  };
  std::vector<ObstacleMesh> meshes;
  for (const Obstacle& o : world.scene().obstacles) {
    ObstacleMesh m{&o, {}, {}, Vec3::Zero()};
    if (o.kind == Obstacle::Kind::sphere) {
      m.centre = o.pose.translation();
    } else {
      drawn_obstacle_triangles(o, m.v, m.t);
      int n = 0;
      for (const Vec3& p : m.v)
        if (finite(p)) {
          m.centre += p;
          ++n;
        }
      if (n > 0) m.centre /= n;
    }
    meshes.push_back(std::move(m));
  }

  // The camera.
  const double facing = is_body(robot) ? body_facing(robot) : 0.0;
  const Vec3 front(std::cos(facing), std::sin(facing), 0.0);
  const Vec3 right = front.cross(Vec3::UnitZ());  // the body's right
  const double az = options.azimuth_deg * pi / 180.0, el = std::clamp(options.elevation_deg, -85.0, 85.0) * pi / 180.0;
  const Vec3 dir = std::cos(el) * (std::cos(az) * front + std::sin(az) * right) + std::sin(el) * Vec3::UnitZ();
  const double fov = std::clamp(options.fov_deg, 5.0, 120.0) * pi / 180.0;
  const double f_px = 0.5 * H / std::tan(0.5 * fov);
  // The camera's axes do not depend on its distance: fit the distance to the points that must
  // be in the picture (the body's capsule ends and spheres grown by their radius, and the
  // targets; obstacles may run out of the picture), each within 44 % of the width and height from the
  // centre: a point at (x, y, z0) from the look-at point in camera axes needs
  // d >= f |x| / (0.44 W) - z0 and likewise for y.
  const Vec3 fw = -dir;
  Vec3 fr = fw.cross(Vec3::UnitZ());
  if (fr.norm() < 1e-9) fr = right;
  fr.normalize();
  const Vec3 fu = fr.cross(fw);
  std::vector<Vec3> must;
  for (const auto& c : body.capsules)
    for (const Vec3& p : {c.a, c.b})
      for (int k = 0; k < 6; ++k) must.push_back(p + c.r * ((k & 1) ? 1.0 : -1.0) * Vec3::Unit(k / 2));
  for (const SvgTarget& t : targets) must.push_back(t.point);
  double reach = 0.0, fit_distance = 0.0;
  for (const Vec3& p : must) {
    if (!finite(p)) continue;
    const Vec3 d = p - look;
    reach = std::max(reach, d.norm());
    const double x = d.dot(fr), y = d.dot(fu), z0 = d.dot(fw);
    fit_distance = std::max({fit_distance, f_px * std::abs(x) / (0.44 * W) - z0, f_px * std::abs(y) / (0.44 * (H - 40)) - z0,
                             0.1 - z0});
  }
  const double distance = options.distance_m > 0.0 ? options.distance_m : std::max(fit_distance, 0.3);
  Camera cam;
  cam.c = look + distance * dir;
  cam.w = -dir;
  cam.r = cam.w.cross(Vec3::UnitZ());
  if (cam.r.norm() < 1e-9) cam.r = right;
  cam.r.normalize();
  cam.u = cam.r.cross(cam.w);
  cam.f = f_px;
  cam.cx = 0.5 * W;
  cam.cy = 0.5 * H + 12.0;  // below the title
  cam.near = std::max(0.01, 0.02 * distance);
  // The light: from above, a little to the left of and behind the camera.
  const Vec3 light = (0.55 * -cam.w + 0.75 * cam.u - 0.35 * cam.r).normalized();

  std::vector<Piece> pieces;
  auto add_piece = [&](std::vector<Piece>& to, double depth, std::string svg) {
    to.push_back({depth, pieces.size() + to.size(), std::move(svg)});
  };

  // Points along the body's capsules: an obstacle that hides one of them from the camera is
  // drawn translucent, over the body.
  struct Sample {
    Vec3 p;
    double r;
  };
  std::vector<Sample> samples;
  for (const auto& c : body.capsules)
    for (double t : {0.0, 0.25, 0.5, 0.75, 1.0}) samples.push_back({c.a + t * (c.b - c.a), c.r});
  // Whether the triangle lies between the camera and a sample (Moller-Trumbore on the ray from
  // the camera to the sample's centre, short of the sample's surface).
  auto hides_body = [&](const std::array<Vec3, 3>& tri) {
    const Vec3 e1 = tri[1] - tri[0], e2 = tri[2] - tri[0];
    for (const Sample& sm : samples) {
      const Vec3 d = sm.p - cam.c;
      const double len = d.norm();
      if (!(len > sm.r + 0.01)) continue;
      const Vec3 pv = d.cross(e2);
      const double det = e1.dot(pv);
      if (std::abs(det) < 1e-12) continue;
      const Vec3 tv = cam.c - tri[0];
      const double u = tv.dot(pv) / det;
      if (u < 0 || u > 1) continue;
      const Vec3 qv = tv.cross(e1);
      const double v = d.dot(qv) / det;
      if (v < 0 || u + v > 1) continue;
      const double t = e2.dot(qv) / det;
      if (t > 0 && t < 1.0 - (sm.r + 0.01) / len) return true;
    }
    return false;
  };

  // A flat-shaded triangle (world corners), its depth its centre's.
  auto face = [&](std::vector<Piece>& to, const std::array<Vec3, 3>& tri, const Rgb& base, const std::string& cls,
                  const std::string& title) {
    std::vector<Vec3> pc = {cam.cam(tri[0]), cam.cam(tri[1]), cam.cam(tri[2])};
    for (const Vec3& p : pc)
      if (!p.allFinite()) return;
    const std::vector<Vec3> clipped = clip_near(pc, cam.near);
    if (clipped.size() < 3) return;
    std::vector<Vec2> pts;
    for (const Vec3& p : clipped) pts.push_back(cam.project(p));
    double area = 0.0;
    for (size_t i = 0; i < pts.size(); ++i) area += cross2(Vec2::Zero(), pts[i], pts[(i + 1) % pts.size()]);
    if (std::abs(area) < 0.02) return;  // seen edge-on
    const Vec3 n = (tri[1] - tri[0]).cross(tri[2] - tri[0]);
    if (!(n.norm() > 0)) return;
    const std::string fill = hex(shade(base, n, light));
    const double depth = (pc[0].z() + pc[1].z() + pc[2].z()) / 3.0;
    add_piece(to, depth, "<polygon class=\"" + cls + "\" points=\"" + polygon_points(pts) + "\" fill=\"" + fill +
                             "\" stroke=\"" + fill + "\" stroke-width=\"0.6\" stroke-linejoin=\"round\"><title>" +
                             title + "</title></polygon>");
  };

  // Obstacles: those that hide part of the body go, whole, into a translucent group drawn over
  // it (one group per obstacle, so that its own faces do not show through each other).
  struct Occluder {
    double depth;  // of its farthest face
    std::string name;
    std::vector<Piece> faces;
  };
  std::vector<Occluder> occluders;
  for (const ObstacleMesh& m : meshes) {
    const Obstacle& o = *m.o;
    const std::string title = escape(o.name);
    std::vector<Piece> own;
    bool hides = false;
    if (o.kind == Obstacle::Kind::sphere) {
      const Vec3 c = o.pose.translation();
      const Vec3 pc = cam.cam(c);
      if (!pc.allFinite() || pc.z() < cam.near || !std::isfinite(o.radius)) continue;
      const Vec2 sc = cam.project(pc);
      add_piece(own, pc.z(), "<circle class=\"obstacle\" cx=\"" + num(sc.x()) + "\" cy=\"" + num(sc.y()) + "\" r=\"" +
                                 num(o.radius * cam.f / pc.z()) + "\" fill=\"url(#ball-obstacle)\" stroke=\"" +
                                 std::string(kObstacleStroke) + "\" stroke-width=\"0.8\"><title>" + title +
                                 "</title></circle>");
      for (const Sample& sm : samples) {  // the sphere between the camera and the sample
        const Vec3 d = sm.p - cam.c;
        const double len = d.norm(), t = std::clamp((c - cam.c).dot(d) / (len * len), 0.0, 1.0);
        if (len > 0 && t < 1.0 - (sm.r + 0.01) / len && (cam.c + t * d - c).norm() < o.radius) hides = true;
      }
    } else {
      const bool convex = o.kind == Obstacle::Kind::box || o.convex;
      // A CAD part's own colour, a third of the way to the neutral grey (svg.cpp does the same).
      const Rgb base = o.color ? mix(Rgb{(*o.color)[0], (*o.color)[1], (*o.color)[2]}, kObstacleBase, 0.35) : kObstacleBase;
      for (const auto& t : m.t) {
        bool ok = true;
        for (int k = 0; k < 3; ++k)
          if (t[k] < 0 || t[k] >= static_cast<int>(m.v.size()) || !finite(m.v[t[k]])) ok = false;
        if (!ok) continue;
        const std::array<Vec3, 3> tri = {m.v[t[0]], m.v[t[1]], m.v[t[2]]};
        if (convex) {  // back faces of a convex solid are hidden by its front faces
          Vec3 n = (tri[1] - tri[0]).cross(tri[2] - tri[0]);
          const Vec3 mid = (tri[0] + tri[1] + tri[2]) / 3.0;
          if (n.dot(mid - m.centre) < 0) n = -n;
          if (n.dot(cam.c - mid) <= 0) continue;
        }
        if (!hides && hides_body(tri)) hides = true;
        face(own, tri, base, "obstacle", title);
      }
    }
    if (own.empty()) continue;
    if (hides) {
      double far = -INFINITY;
      for (const Piece& p : own) far = std::max(far, p.depth);
      occluders.push_back({far, title, std::move(own)});
    } else {
      for (Piece& p : own) pieces.push_back(std::move(p));
    }
  }

  // The body: capsules as round-capped strokes (outline, body, a highlight towards the light),
  // boxes as shaded faces.
  const Rgb body_c = mix(kEndColour, kWhite, 0.15), line_c = mix(kEndColour, kBlack, 0.45),
            high_c = mix(kEndColour, kWhite, 0.6);
  for (const auto& c : body.capsules) {
    Vec3 a = cam.cam(c.a), b = cam.cam(c.b);
    if (!a.allFinite() || !b.allFinite() || !std::isfinite(c.r)) continue;
    if (!clip_segment(a, b, cam.near)) continue;
    const Vec2 pa = cam.project(a), pb = cam.project(b);
    const double zm = 0.5 * (a.z() + b.z());
    const double w = std::max(2.0 * c.r * cam.f / zm, 1.5);
    const Vec2 off(0.0, -0.18 * w);  // the highlight sits towards the light, above the middle
    const std::string coords = "x1=\"" + num(pa.x()) + "\" y1=\"" + num(pa.y()) + "\" x2=\"" + num(pb.x()) +
                               "\" y2=\"" + num(pb.y()) + "\"";
    const std::string hcoords = "x1=\"" + num(pa.x() + off.x()) + "\" y1=\"" + num(pa.y() + off.y()) + "\" x2=\"" +
                                num(pb.x() + off.x()) + "\" y2=\"" + num(pb.y() + off.y()) + "\"";
    add_piece(pieces, zm, "<g class=\"body\"><line " + coords + " stroke=\"" + hex(line_c) + "\" stroke-width=\"" +
                      num(w + 1.6) + "\" stroke-linecap=\"round\"/><line " + coords + " stroke=\"" + hex(body_c) +
                      "\" stroke-width=\"" + num(w) + "\" stroke-linecap=\"round\"/><line " + hcoords +
                      " stroke=\"" + hex(high_c) + "\" stroke-width=\"" + num(0.3 * w) +
                      "\" stroke-linecap=\"round\" stroke-opacity=\"0.55\"/></g>");
  }
  for (const auto& corners : body.boxes)
    for (const auto& t : box_triangles()) {
      const std::array<Vec3, 3> tri = {corners[t[0]], corners[t[1]], corners[t[2]]};
      face(pieces, tri, body_c, "body", "body");
    }

  // Painter's order: farthest first.
  std::stable_sort(pieces.begin(), pieces.end(), [](const Piece& x, const Piece& y) {
    return x.depth != y.depth ? x.depth > y.depth : x.order < y.order;
  });

  std::string out;
  out.reserve(64 * 1024);
  const std::string title = options.title.empty() ? robot.name + ", end posture in perspective" : options.title;
  const std::string caption =
      fmt("camera %.0f\u00b0 to the %s of the front, %.0f\u00b0 above, %.2f m from the body's centre",
          std::abs(options.azimuth_deg), options.azimuth_deg >= 0 ? "right" : "left", options.elevation_deg, distance);
  out += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" class=\"perspective\" width=\"" + num(W) +
         "\" height=\"" + num(H) + "\" viewBox=\"0 0 " + num(W) + " " + num(H) + "\" font-family=\"" + kFont + "\">\n";
  out += "<title>" + escape(title) + "</title>\n<desc>" + escape(caption) + ". Drawn by manikin.</desc>\n";
  out += "<defs><radialGradient id=\"ball-obstacle\" cx=\"38%\" cy=\"32%\" r=\"70%\"><stop offset=\"0\" stop-color=\"" +
         hex(mix(kObstacleBase, kWhite, 0.5)) + "\"/><stop offset=\"1\" stop-color=\"" +
         hex(shade(kObstacleBase, Vec3::UnitX(), Vec3::UnitY())) + "\"/></radialGradient></defs>\n";
  out += "<rect x=\"0\" y=\"0\" width=\"" + num(W) + "\" height=\"" + num(H) + "\" fill=\"#ffffff\"/>\n";

  // The floor under a body: a faint grid, every 25 cm around it, behind everything else.
  if (is_body(robot)) {
    const double z = focus.lo.z(), step = 0.25, ext = std::ceil((reach + 0.5) / step) * step;
    const double gx = std::round(look.x() / step) * step, gy = std::round(look.y() / step) * step;
    std::string d;
    for (double k = -ext; k <= ext + 1e-9; k += step)
      for (int axis = 0; axis < 2; ++axis) {
        Vec3 a = axis == 0 ? Vec3(gx + k, gy - ext, z) : Vec3(gx - ext, gy + k, z);
        Vec3 b = axis == 0 ? Vec3(gx + k, gy + ext, z) : Vec3(gx + ext, gy + k, z);
        a = cam.cam(a);
        b = cam.cam(b);
        if (!clip_segment(a, b, cam.near)) continue;
        const Vec2 pa = cam.project(a), pb = cam.project(b);
        path_cmd(d, 'M', pa.x(), pa.y());
        path_cmd(d, 'L', pb.x(), pb.y());
      }
    if (!d.empty()) out += "<path class=\"floor\" d=\"" + d + "\" fill=\"none\" stroke=\"#e3e6ea\" stroke-width=\"0.8\"/>\n";
  }
  for (const Piece& p : pieces) out += p.svg + "\n";
  // The obstacles that hide part of the body, translucent over it, farthest first.
  auto by_depth = [](const Piece& x, const Piece& y) { return x.depth != y.depth ? x.depth > y.depth : x.order < y.order; };
  std::stable_sort(occluders.begin(), occluders.end(),
                   [](const Occluder& x, const Occluder& y) { return x.depth > y.depth; });
  for (Occluder& oc : occluders) {
    std::stable_sort(oc.faces.begin(), oc.faces.end(), by_depth);
    out += "<g class=\"occluder\" opacity=\"0.32\"><title>" + oc.name + " (in front of the body)</title>\n";
    for (const Piece& p : oc.faces) out += p.svg + "\n";
    out += "</g>\n";
  }

  // The targets, on top: a cross, the tolerance as a dashed circle, the label inside the
  // picture.
  for (const SvgTarget& t : targets) {
    const Vec3 pc = cam.cam(t.point);
    if (pc.z() < cam.near) continue;
    const Vec2 p = cam.project(pc);
    const double a = 7.0;
    out += "<g class=\"target\">";
    if (t.tolerance > 0.0 && std::isfinite(t.tolerance))
      out += "<circle cx=\"" + num(p.x()) + "\" cy=\"" + num(p.y()) + "\" r=\"" + num(t.tolerance * cam.f / pc.z()) +
             "\" fill=\"" + kTargetColour + "\" fill-opacity=\"0.15\" stroke=\"" + kTargetColour +
             "\" stroke-width=\"1.2\" stroke-dasharray=\"3,2\"/>";
    out += "<path d=\"M" + num(p.x() - a) + "," + num(p.y() - a) + "L" + num(p.x() + a) + "," + num(p.y() + a) + "M" +
           num(p.x() - a) + "," + num(p.y() + a) + "L" + num(p.x() + a) + "," + num(p.y() - a) +
           "\" stroke=\"#ffffff\" stroke-width=\"4.5\" stroke-linecap=\"round\"/>";
    out += "<path d=\"M" + num(p.x() - a) + "," + num(p.y() - a) + "L" + num(p.x() + a) + "," + num(p.y() + a) + "M" +
           num(p.x() - a) + "," + num(p.y() + a) + "L" + num(p.x() + a) + "," + num(p.y() - a) + "\" stroke=\"" +
           kTargetColour + "\" stroke-width=\"2.2\" stroke-linecap=\"round\"/>";
    if (!t.label.empty()) {
      const double fs = 11.0, w = text_width(t.label, fs);
      double x = p.x() + a + 3, y = p.y() + a + fs;
      if (x + w > W - 4) x = p.x() - a - 3 - w;
      if (y > H - 4) y = p.y() - a - 3;
      x = std::clamp(x, 4.0, std::max(4.0, W - 4 - w));
      out += "<text class=\"target-label\" x=\"" + num(x) + "\" y=\"" + num(y) + "\" font-size=\"" + num(fs) +
             "\" fill=\"" + kTargetColour + "\" stroke=\"#ffffff\" stroke-width=\"3\" paint-order=\"stroke\">" +
             escape(t.label) + "</text>";
    }
    out += "</g>\n";
  }
  out += "<text class=\"title\" x=\"12\" y=\"20\" font-size=\"14\" font-weight=\"bold\" fill=\"#111111\">" + escape(title) +
         "</text>\n";
  out += "<text class=\"caption\" x=\"12\" y=\"" + num(H - 10) + "\" font-size=\"10.5\" fill=\"#555555\">" +
         escape(caption) + "</text>\n";
  out += "</svg>\n";
  return out;
}

}  // namespace manikin
