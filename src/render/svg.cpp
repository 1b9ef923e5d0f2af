// SVG pictures of a planned motion, like the design paper's figures.
//
// Written by hand on purpose: SVG is a small, dependency-free text format, and the few
// primitives a figure needs (polygons, thick round-capped lines for capsules, circles, text)
// are easier to emit as strings than to pull a graphics library into the build for.
//
// What is drawn, back to front, in each view: a faint grid at the tick spacing, the obstacles
// (boxes as the convex hull of their projection, spheres as circles, meshes as the union of
// their projected triangles with the silhouette edges outlined), the arm: the start posture
// faint, the evenly spaced waypoints fainter, the end posture last and at full strength, so
// that the start never hides where the motion ends; colour going from the start colour to the
// end colour; the end-effector trace, the target (cross and tolerance circle, its label
// inside the frame) and the stall points (red, numbered). A planar robot gets one top view; a
// spatial one three orthographic views at one common scale: for the manikin its sagittal,
// frontal and top views, which follow the way it faces (svg_internal.hpp's body_views), for
// another robot the same views named by their axes (x-z from -y, y-z from +x, top). Coordinates
// are computed here in pixels (SVG's y axis points down, so world v is flipped), which keeps
// stroke widths in pixels and capsule widths true to scale.
//
// render_svg runs in named stages (the end of this file): what is drawn (what_is_drawn: the
// postures, the hand's trace, the stalls, the obstacles' triangles, the targets), the world
// window (focus_box, world_window), the views and the page's layout (choose_views,
// view_scale, stats_line, layout_views, page_width), the legend (legend_items, place_legend),
// then the page: draw_page_header, one draw_view per view (draw_view_header, draw_grid,
// draw_scene, draw_robot, draw_front_outlines, draw_path, draw_targets, draw_stalls,
// draw_axes) and draw_legend. The helpers the motion-capture picture (mocap_svg.cpp) shares
// are declared in svg_internal.hpp and defined first, in namespace svg_internal.
#include "manikin/render.hpp"

#include "manikin/kinematics.hpp"
#include "manikin/robot.hpp"
#include "manikin/scene.hpp"

#include "svg_internal.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <unordered_set>
#include <unordered_map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace manikin {

// ==== shared with mocap_svg.cpp (svg_internal.hpp) ========================================

namespace svg_internal {

// ---- text ---------------------------------------------------------------------------------

// A coordinate or length in pixels, two decimals, trailing zeros trimmed, never "nan"/"inf"
// (callers skip non-finite geometry; this is the last guard that keeps the file valid).
std::string num(double v) {
  if (!std::isfinite(v)) v = 0.0;
  if (std::abs(v) < 0.005) v = 0.0;  // no "-0"
  char buf[48];
  auto res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, 2);
  std::string s(buf, res.ptr);
  if (s.find('.') != std::string::npos) {
    while (!s.empty() && s.back() == '0') s.pop_back();
    if (!s.empty() && s.back() == '.') s.pop_back();
  }
  return s;
}

// Path data: one command letter and its coordinates appended in place (also avoids GCC 12's
// false -Wrestrict on `"M" + std::string` chains inside loops).
void path_cmd(std::string& d, char c, double x) {
  d += c;
  d += num(x);
}
void path_cmd(std::string& d, char c, double x, double y) {
  path_cmd(d, c, x);
  d += ',';
  d += num(y);
}

// Text content and attribute values: XML's five special characters escaped, control
// characters (not allowed in XML 1.0) dropped. UTF-8 passes through.
std::string escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char ch : text) {
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default:
        if (static_cast<unsigned char>(ch) < 0x20 && ch != '\t' && ch != '\n') break;
        out += ch;
    }
  }
  return out;
}

// Rough width of a text in px for layout (Helvetica-like, average glyph about 0.55 em).
double text_width(std::string_view text, double font_px) {
  double n = 0;
  for (unsigned char ch : text)
    if ((ch & 0xC0) != 0x80) n += 1;  // count UTF-8 code points
  return n * font_px * 0.56;
}

// ---- colour -------------------------------------------------------------------------------

Rgb mix(const Rgb& a, const Rgb& b, double t) {
  return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t};
}
std::string hex(const Rgb& c) {
  auto byte = [](double v) { return static_cast<int>(std::lround(std::clamp(v, 0.0, 1.0) * 255)); };
  return fmt("#%02x%02x%02x", byte(c.r), byte(c.g), byte(c.b));
}

Rgb ramp(double t) {
  return t < 0.5 ? mix(kStartColour, kMidColour, 2 * t) : mix(kMidColour, kEndColour, 2 * t - 1);
}

// ---- geometry -----------------------------------------------------------------------------

double cross2(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Andrew's monotone chain; counter-clockwise in the plane the points are given in.
std::vector<Vec2> convex_hull(std::vector<Vec2> pts) {
  std::sort(pts.begin(), pts.end(), [](const Vec2& a, const Vec2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  std::vector<Vec2> h(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross2(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross2(h[k - 2], h[k - 1], pts[i - 1]) <= 0) --k;
    h[k++] = pts[i - 1];
  }
  h.resize(k - 1);
  return h;
}

// The "nice" number 1, 2, 5 x 10^k nearest to x (in ratio).
double nice_round(double x) {
  if (!(x > 0) || !std::isfinite(x)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(x)));
  double best = p, best_err = std::numeric_limits<double>::infinity();
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    const double err = std::abs(std::log(m * p / x));
    if (err < best_err) best = m * p, best_err = err;
  }
  return best;
}

// A length in m as a label in cm ("10 cm", "0.5 cm").
std::string cm_label(double metres, double spacing) {
  const double cm = metres * 100.0;
  const double step_cm = spacing * 100.0;
  int decimals = 0;
  if (step_cm < 1.0) decimals = std::min(6, static_cast<int>(std::ceil(-std::log10(step_cm) - 1e-9)));
  std::string s = fmt("%.*f", decimals, cm);
  if (s.find_first_not_of("-0.") == std::string::npos) s = "0";
  return s;
}

// ---- obstacles, simplified for drawing ------------------------------------------------------

void cluster_vertices(std::vector<Vec3>& vertices, std::vector<std::array<int, 3>>& triangles, size_t max_triangles) {
  if (triangles.size() <= max_triangles || vertices.empty()) return;
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Vec3& p : vertices)
    if (p.allFinite()) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  const double extent = (hi - lo).maxCoeff();
  if (!(extent > 0.0)) return;
  // A closed surface cut by a grid of g cells a side keeps about 2 triangles per cell it
  // crosses, some g^2 of them: start there and coarsen until the count fits.
  int g = std::max(2, static_cast<int>(std::sqrt(static_cast<double>(max_triangles) / 4.0)));
  for (; g >= 2; g = g * 3 / 4) {
    const double cell = extent / g * (1.0 + 1e-9);
    std::unordered_map<long long, int> cell_of;
    std::vector<Vec3> sum;
    std::vector<int> count, id(vertices.size(), -1);
    for (size_t i = 0; i < vertices.size(); ++i) {
      const Vec3& p = vertices[i];
      if (!p.allFinite()) continue;
      const Eigen::Vector3i c = ((p - lo) / cell).array().floor().cast<int>();
      const long long key = (static_cast<long long>(c.x()) * (g + 1) + c.y()) * (g + 1) + c.z();
      const auto [it, fresh] = cell_of.emplace(key, static_cast<int>(sum.size()));
      if (fresh) {
        sum.push_back(Vec3::Zero());
        count.push_back(0);
      }
      sum[static_cast<size_t>(it->second)] += p;
      ++count[static_cast<size_t>(it->second)];
      id[i] = it->second;
    }
    std::vector<std::array<int, 3>> kept;
    std::unordered_set<long long> seen;
    for (const auto& t : triangles) {
      std::array<int, 3> c{};
      bool ok = true;
      for (int k = 0; k < 3; ++k) {
        ok = ok && t[k] >= 0 && t[k] < static_cast<int>(id.size()) && id[static_cast<size_t>(t[k])] >= 0;
        if (ok) c[k] = id[static_cast<size_t>(t[k])];
      }
      if (!ok || c[0] == c[1] || c[1] == c[2] || c[0] == c[2]) continue;
      std::array<int, 3> sorted = c;
      std::sort(sorted.begin(), sorted.end());
      const long long n = static_cast<long long>(sum.size());
      if (!seen.insert((static_cast<long long>(sorted[0]) * n + sorted[1]) * n + sorted[2]).second) continue;
      kept.push_back(c);
    }
    if (kept.size() <= max_triangles || g == 2) {
      vertices.resize(sum.size());
      for (size_t i = 0; i < sum.size(); ++i) vertices[i] = sum[i] / count[i];
      triangles = std::move(kept);
      return;
    }
  }
}

void drawn_obstacle_triangles(const Obstacle& o, std::vector<Vec3>& vertices, std::vector<std::array<int, 3>>& triangles) {
  obstacle_triangles(o, vertices, triangles);
  cluster_vertices(vertices, triangles, kMaxDrawnTriangles);
}

// ---- one view -----------------------------------------------------------------------------

const char* axis_name(int i) { return i == 0 ? "x" : i == 1 ? "y" : "z"; }

namespace {

// The world axis a unit vector lies along, and its sign.
std::pair<int, double> world_axis(const Vec3& d) {
  int i = 0;
  d.cwiseAbs().maxCoeff(&i);
  return {i, d[i] >= 0 ? 1.0 : -1.0};
}

// "x", "\u2212y": a view direction as an axis name.
std::string signed_axis(int axis, double sign) { return std::string(sign < 0 ? "\u2212" : "") + axis_name(axis); }

}  // namespace

View make_view(std::string key, std::string label, const Vec3& right, const Vec3& up) {
  const auto [u, su] = world_axis(right);
  const auto [v, sv] = world_axis(up);
  if (u == v) throw std::invalid_argument("make_view: the right and up directions must be different axes");
  View view;
  view.key = std::move(key);
  view.label = std::move(label);
  view.u = u;
  view.v = v;
  view.su = su;
  view.sv = sv;
  // The viewer sits on the side right x up points to, looking back along it.
  const Vec3 toward = Vec3::Unit(u).cross(Vec3::Unit(v)) * (su * sv);
  view.toward = toward[3 - u - v] >= 0 ? 1.0 : -1.0;
  return view;
}

std::vector<View> body_views(double facing) {
  if (!std::isfinite(facing)) facing = 0.0;
  const double quarter = 0.5 * pi;
  const double k = std::round(facing / quarter);
  const double snapped = k * quarter;
  double off = std::remainder(facing - snapped, 2 * pi) * 180.0 / pi;
  const Vec3 f = Vec3(std::cos(snapped), std::sin(snapped), 0.0).unaryExpr([](double c) { return std::round(c); });
  const Vec3 z = Vec3::UnitZ();
  const Vec3 left = z.cross(f);
  auto axes = [](const Vec3& right, const Vec3& up) {
    const auto [u, su] = world_axis(right);
    const auto [v, sv] = world_axis(up);
    return signed_axis(u, su) + "\u2013" + signed_axis(v, sv);
  };
  const std::string turned = std::abs(off) > 0.5 ? fmt(", body turned %+.0f\u00b0", off) : std::string();
  return {make_view("sagittal", "sagittal view, from the right (" + axes(f, z) + turned + ")", f, z),
          make_view("frontal", "frontal view, from the front (" + axes(left, z) + turned + ")", left, z),
          make_view("top", "top view, from above (" + axes(f, left) + turned + ")", f, left)};
}

std::vector<View> axis_views() {
  return {make_view("xz", "x\u2013z view, from \u2212y", Vec3::UnitX(), Vec3::UnitZ()),
          make_view("yz", "y\u2013z view, from +x", Vec3::UnitY(), Vec3::UnitZ()),
          make_view("top", "top view, from above (x\u2013y)", Vec3::UnitX(), Vec3::UnitY())};
}

bool is_body(const Robot& robot) {
  return robot.model.frame_index("pelvis") >= 0 && robot.model.dof_index("lumbar_flexion") >= 0;
}

double body_facing(const Robot& robot) {
  const Vec3 fwd = robot.model.base().linear() * Vec3::UnitX();
  if (!fwd.allFinite() || std::hypot(fwd.x(), fwd.y()) < 1e-9) return 0.0;
  return std::atan2(fwd.y(), fwd.x());
}

Rect place_label(const View& v, const Vec2& p, double w, double h, double gap, const std::vector<Rect>& taken) {
  const double g = gap, g2 = gap + h + 4;
  // offsets of the rectangle's left and bottom edges from p
  const std::array<std::array<double, 2>, 8> offsets = {{{g, g + h}, {g, -g}, {-g - w, g + h}, {-g - w, -g},
                                                         {g, g2 + h}, {g, -g2}, {-g - w, g2 + h}, {-g - w, -g2}}};
  const double fx0 = v.fx + 2, fy0 = v.fy + 2, fx1 = v.fx + v.fw - 2, fy1 = v.fy + v.fh - 2;
  auto rect = [&](const std::array<double, 2>& off) {
    return Rect{p.x() + off[0], p.y() + off[1] - h, p.x() + off[0] + w, p.y() + off[1]};
  };
  auto inside = [&](const Rect& r) { return r.x0 >= fx0 && r.x1 <= fx1 && r.y0 >= fy0 && r.y1 <= fy1; };
  const Rect* first_inside = nullptr;
  std::array<Rect, 8> rects{};
  for (size_t i = 0; i < offsets.size(); ++i) {
    rects[i] = rect(offsets[i]);
    if (!inside(rects[i])) continue;
    if (!first_inside) first_inside = &rects[i];
    bool free = true;
    for (const Rect& t : taken)
      if (rects[i].overlaps(t)) free = false;
    if (free) return rects[i];
  }
  if (first_inside) return *first_inside;
  // Nothing fits as it is (a label wider than the frame, a point outside it): the first place,
  // moved into the frame as far as it goes.
  Rect r = rects[0];
  const double dx = r.x1 > fx1 ? fx1 - r.x1 : 0.0, dy = r.y1 > fy1 ? fy1 - r.y1 : 0.0;
  r = {r.x0 + dx, r.y0 + dy, r.x1 + dx, r.y1 + dy};
  const double dx2 = r.x0 < fx0 ? fx0 - r.x0 : 0.0, dy2 = r.y0 < fy0 ? fy0 - r.y0 : 0.0;
  return {r.x0 + dx2, r.y0 + dy2, r.x1 + dx2, r.y1 + dy2};
}

std::string points_attr(const std::vector<Vec2>& pts) {
  std::string s;
  for (size_t i = 0; i < pts.size(); ++i) {
    if (i) s += ' ';
    s += num(pts[i].x()) + "," + num(pts[i].y());
  }
  return s;
}

void draw_posture(std::string& out, const View& view, const Robot& robot, const PostureDraw& pd) {
  const Rgb fill_c = pd.role == "waypoint" ? pd.colour : mix(pd.colour, kWhite, 0.30);
  const Rgb line_c = mix(pd.colour, kBlack, 0.35);
  const std::string fill = hex(fill_c), line = hex(line_c);
  out += "<g class=\"posture " + pd.role + "\"";
  if (pd.opacity < 1.0) out += " opacity=\"" + fmt("%.2f", pd.opacity) + "\"";
  out += ">\n";

  // Links, farthest from the viewer first, so that nearer links overlap farther ones.
  std::vector<std::pair<double, size_t>> order;
  for (size_t i = 0; i < robot.links.size(); ++i) {
    const LinkShape& L = robot.links[i];
    if (L.frame < 0 || L.frame >= static_cast<int>(pd.frames.size())) continue;
    const Frame& F = pd.frames[L.frame];
    const Vec3 c = L.kind == LinkShape::Kind::capsule ? F.apply(0.5 * (L.a + L.b)) : F.apply(L.a);
    order.emplace_back(view.depth(c), i);
  }
  std::stable_sort(order.begin(), order.end());

  for (const auto& [depth, i] : order) {
    const LinkShape& L = robot.links[i];
    const Frame& F = pd.frames[L.frame];
    switch (L.kind) {
      case LinkShape::Kind::capsule: {
        const Vec3 a = F.apply(L.a), b = F.apply(L.b);
        if (!finite(a) || !finite(b)) break;
        const Vec2 pa = view.px(a), pb = view.px(b);
        const double w = 2.0 * L.radius * view.s;
        const std::string coords = "x1=\"" + num(pa.x()) + "\" y1=\"" + num(pa.y()) + "\" x2=\"" + num(pb.x()) +
                                   "\" y2=\"" + num(pb.y()) + "\"";
        if (w < 2.0) {
          out += "<line " + coords + " stroke=\"" + line + "\" stroke-width=\"2\" stroke-linecap=\"round\"/>\n";
        } else {
          out += "<line " + coords + " stroke=\"" + line + "\" stroke-width=\"" + num(w + 2.0) +
                 "\" stroke-linecap=\"round\"/>";
          out += "<line " + coords + " stroke=\"" + fill + "\" stroke-width=\"" + num(w) +
                 "\" stroke-linecap=\"round\"/>\n";
        }
        break;
      }
      case LinkShape::Kind::box: {
        std::vector<Vec2> pts;
        for (int k = 0; k < 8; ++k) {
          const Vec3 corner = L.a + 0.5 * Vec3((k & 1) ? L.size.x() : -L.size.x(),
                                               (k & 2) ? L.size.y() : -L.size.y(),
                                               (k & 4) ? L.size.z() : -L.size.z());
          const Vec3 w = F.apply(corner);
          if (finite(w)) pts.push_back(view.px(w));
        }
        const std::vector<Vec2> hull = convex_hull(pts);
        if (hull.size() < 2) break;
        out += "<polygon points=\"" + points_attr(hull) + "\" fill=\"" + fill + "\" stroke=\"" + line +
               "\" stroke-width=\"1.2\" stroke-linejoin=\"round\"/>\n";
        break;
      }
      case LinkShape::Kind::sphere: {
        const Vec3 c = F.apply(L.a);
        if (!finite(c)) break;
        const Vec2 p = view.px(c);
        out += "<circle cx=\"" + num(p.x()) + "\" cy=\"" + num(p.y()) + "\" r=\"" +
               num(std::max(L.radius * view.s, 1.0)) + "\" fill=\"" + fill + "\" stroke=\"" + line +
               "\" stroke-width=\"1.2\"/>\n";
        break;
      }
    }
  }

  // Joints: small open circles at the origin of every moving frame.
  const KinematicModel& model = robot.model;
  for (int j = 0; j < model.num_frames() && j < static_cast<int>(pd.frames.size()); ++j) {
    if (model.dof_of_frame(j) < 0) continue;
    const Vec3& o = pd.frames[j].p;
    if (!finite(o)) continue;
    const Vec2 p = view.px(o);
    out += "<circle cx=\"" + num(p.x()) + "\" cy=\"" + num(p.y()) + "\" r=\"2.4\" fill=\"#ffffff\" stroke=\"" +
           line + "\" stroke-width=\"1\"/>";
  }
  out += "\n</g>\n";
}

// The frame origins and link shapes of one posture.
void add_posture(Box3& box, const Robot& robot, const std::vector<Frame>& frames) {
  for (const Frame& F : frames) box.add(F.p);
  for (const LinkShape& L : robot.links) {
    if (L.frame < 0 || L.frame >= static_cast<int>(frames.size())) continue;
    const Frame& F = frames[L.frame];
    switch (L.kind) {
      case LinkShape::Kind::capsule: box.add(F.apply(L.a), L.radius); box.add(F.apply(L.b), L.radius); break;
      case LinkShape::Kind::sphere: box.add(F.apply(L.a), L.radius); break;
      case LinkShape::Kind::box:
        for (int k = 0; k < 8; ++k)
          box.add(F.apply(L.a + 0.5 * Vec3((k & 1) ? L.size.x() : -L.size.x(), (k & 2) ? L.size.y() : -L.size.y(),
                                           (k & 4) ? L.size.z() : -L.size.z())));
        break;
    }
  }
}

// ---- views and layout ---------------------------------------------------------------------

Scale view_scale(const std::vector<View>& views, const Box3& window, double view_size_px) {
  double extent = 0.0;
  for (const View& v : views)
    extent = std::max({extent, window.hi[v.u] - window.lo[v.u], window.hi[v.v] - window.lo[v.v]});
  if (!(extent > 1e-6)) extent = 0.1;
  const double view_px = std::max(view_size_px, 120.0);
  Scale sc;
  sc.s = (view_px - 2 * kInner) / extent;  // px per m, the same in every view
  sc.tick = nice_round(extent / 5.0);
  return sc;
}

// Places the views side by side in one row (each frame large enough for its content and its
// header, the content centred).
Row layout_views(std::vector<View>& views, const Box3& window, const Scale& sc) {
  const double s = sc.s, tick = sc.tick;
  double x = kMargin;
  double row_h = 0.0;
  for (View& v : views) {
    const auto [ulo, uhi] = v.range_u(window.lo, window.hi);
    const auto [vlo, vhi] = v.range_v(window.lo, window.hi);
    // centre content in frames made larger than it for the labels
    const double cw = (uhi - ulo) * s + 2 * kInner, ch = (vhi - vlo) * s + 2 * kInner;
    // room above the frame for the view's name and the scale bar
    const double header_w = text_width(v.label, 12) + 24 + tick * s + 8 + text_width(cm_label(tick, tick) + " cm", 11);
    v.fw = std::max({cw, kMinFrameW, header_w});
    v.fh = std::max(ch, kMinFrameH);
    v.s = s;
    const double uc = 0.5 * (ulo + uhi), vc = 0.5 * (vlo + vhi);
    v.u0 = uc - 0.5 * v.fw / s;
    v.u1 = uc + 0.5 * v.fw / s;
    v.v1 = vc + 0.5 * v.fh / s;
    v.v0 = vc - 0.5 * v.fh / s;
    v.x = x;
    v.y = kMargin + kTitleH;
    v.fx = x + kLeftStrip;
    v.fy = v.y + kTopStrip;
    v.panel_w = kLeftStrip + v.fw;
    v.panel_h = kTopStrip + v.fh + kBottomStrip;
    x += v.panel_w + kGap;
    row_h = std::max(row_h, v.panel_h);
  }
  return {x - kGap - kMargin, row_h};
}

// The page's width: the panels or the title and stats, whichever is wider; the panels are
// centred if the text is wider.
double page_width(std::vector<View>& views, double panels_w, const std::string& title, const std::string& stats) {
  const double width = std::max({panels_w, text_width(title, kTitleFont) * 1.05, text_width(stats, kStatsFont)}) + 2 * kMargin;
  const double shift = 0.5 * (width - 2 * kMargin - panels_w);
  for (View& v : views) {
    v.x += shift;
    v.fx += shift;
  }
  return width;
}

// ---- legend --------------------------------------------------------------------------------

// The legend flowed into rows of the page's width; positions relative to the legend's top.
std::vector<Placed> place_legend(const std::vector<LegendItem>& legend, double width) {
  std::vector<Placed> placed;
  double lx = kMargin, ly = 0.0;
  for (const LegendItem& it : legend) {
    const double w = kSwatchW + 6 + text_width(it.label, kLegendFont);
    if (lx > kMargin && lx + w > width - kMargin) {
      lx = kMargin;
      ly += kLegendRowH;
    }
    placed.push_back({lx, ly});
    lx += w + kItemGap;
  }
  return placed;
}

// ---- emitting ------------------------------------------------------------------------------

// The <svg> element's start: size, title, description, one clip path per view, background,
// title and stats lines.
void draw_page_header(std::string& out, double width, double height, const std::string& title, const std::string& stats,
                      const std::vector<View>& views, const std::string& uid) {
  out += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" + num(width) + "\" height=\"" +
         num(height) + "\" viewBox=\"0 0 " + num(width) + " " + num(height) + "\" font-family=\"" + kFont +
         "\">\n";
  out += "<title>" + escape(title) + "</title>\n";
  out += "<desc>" + escape(stats) + ". Drawn by manikin.</desc>\n";
  out += "<defs>\n";
  for (const View& v : views)
    out += "<clipPath id=\"clip-" + v.key + "-" + uid + "\"><rect x=\"" + num(v.fx) + "\" y=\"" + num(v.fy) +
           "\" width=\"" + num(v.fw) + "\" height=\"" + num(v.fh) + "\"/></clipPath>\n";
  out += "</defs>\n";
  out += "<rect x=\"0\" y=\"0\" width=\"" + num(width) + "\" height=\"" + num(height) + "\" fill=\"#ffffff\"/>\n";
  out += "<text class=\"title\" x=\"" + num(kMargin) + "\" y=\"" + num(kMargin + 14) + "\" font-size=\"" +
         num(kTitleFont) + "\" font-weight=\"bold\" fill=\"#111111\">" + escape(title) + "</text>\n";
  out += "<text class=\"stats\" x=\"" + num(kMargin) + "\" y=\"" + num(kMargin + 33) + "\" font-size=\"" +
         num(kStatsFont) + "\" fill=\"#333333\">" + escape(stats) + "</text>\n";
}

// The view's name and scale bar above its frame, and the frame's white background.
void draw_view_header(std::string& out, const View& v, double tick) {
  out += "<text x=\"" + num(v.fx) + "\" y=\"" + num(v.fy - 8) + "\" font-size=\"12\" font-weight=\"bold\" fill=\"#222222\">" +
         escape(v.label) + "</text>\n";
  {
    const double bar = tick * v.s;
    const double bx1 = v.fx + v.fw, bx0 = bx1 - bar, by = v.fy - 9;
    out += "<g class=\"scale-bar\"><path d=\"M" + num(bx0) + "," + num(by - 3) + "V" + num(by + 3) + "M" + num(bx0) + "," +
           num(by) + "H" + num(bx1) + "M" + num(bx1) + "," + num(by - 3) + "V" + num(by + 3) +
           "\" fill=\"none\" stroke=\"#222222\" stroke-width=\"1.5\"/>";
    out += "<text x=\"" + num(bx0 - 5) + "\" y=\"" + num(by + 4) + "\" font-size=\"11\" text-anchor=\"end\" fill=\"#222222\">" +
           cm_label(tick, tick) + " cm</text></g>\n";
  }
  out += "<rect class=\"frame\" x=\"" + num(v.fx) + "\" y=\"" + num(v.fy) + "\" width=\"" + num(v.fw) + "\" height=\"" +
         num(v.fh) + "\" fill=\"#ffffff\" stroke=\"none\"/>\n";
}

// A faint grid at the tick spacing.
void draw_grid(std::string& out, const View& v, double tick) {
  const double s = v.s;
  std::string d;
  for (double k = std::ceil(v.u0 / tick); k * tick <= v.u1; k += 1) {
    const double px = v.fx + (k * tick - v.u0) * s;
    path_cmd(d, 'M', px, v.fy);
    path_cmd(d, 'V', v.fy + v.fh);
  }
  for (double k = std::ceil(v.v0 / tick); k * tick <= v.v1; k += 1) {
    const double py = v.fy + (v.v1 - k * tick) * s;
    path_cmd(d, 'M', v.fx, py);
    path_cmd(d, 'H', v.fx + v.fw);
  }
  if (!d.empty()) out += "<path class=\"grid\" d=\"" + d + "\" fill=\"none\" stroke=\"#e6e8ec\" stroke-width=\"1\"/>\n";
}

// The frame's outline, its ticks and tick labels (cm), the axis names.
void draw_axes(std::string& out, const View& v, double tick) {
  const double s = v.s;
  out += "<rect x=\"" + num(v.fx) + "\" y=\"" + num(v.fy) + "\" width=\"" + num(v.fw) + "\" height=\"" + num(v.fh) +
         "\" fill=\"none\" stroke=\"#555555\" stroke-width=\"1\"/>\n";
  std::string d, labels;
  const double yb = v.fy + v.fh;
  for (double k = std::ceil(v.u0 / tick); k * tick <= v.u1; k += 1) {
    const double px = v.fx + (k * tick - v.u0) * s;
    path_cmd(d, 'M', px, yb);
    d += "v4";
    labels += "<text x=\"" + num(px) + "\" y=\"" + num(yb + 15) + "\" text-anchor=\"middle\">" +
              cm_label(v.su * k * tick, tick) + "</text>";
  }
  for (double k = std::ceil(v.v0 / tick); k * tick <= v.v1; k += 1) {
    const double py = v.fy + (v.v1 - k * tick) * s;
    path_cmd(d, 'M', v.fx, py);
    d += "h-4";
    labels += "<text x=\"" + num(v.fx - 6) + "\" y=\"" + num(py + 3.5) + "\" text-anchor=\"end\">" +
              cm_label(v.sv * k * tick, tick) + "</text>";
  }
  out += "<path d=\"" + d + "\" stroke=\"#555555\" stroke-width=\"1\"/>\n";
  out += "<g class=\"ticks\" font-size=\"10\" fill=\"#444444\">" + labels + "</g>\n";
  const double ax = v.fx + 0.5 * v.fw, ay = yb + 31;
  out += "<text x=\"" + num(ax) + "\" y=\"" + num(ay) + "\" font-size=\"11\" text-anchor=\"middle\" fill=\"#222222\">" +
         std::string(axis_name(v.u)) + (v.su < 0 ? " (cm, growing to the left)" : " (cm)") + "</text>\n";
  const double lx = v.fx - 34, ly = v.fy + 0.5 * v.fh;
  out += "<text x=\"" + num(lx) + "\" y=\"" + num(ly) + "\" font-size=\"11\" text-anchor=\"middle\" fill=\"#222222\" transform=\"rotate(-90 " +
         num(lx) + " " + num(ly) + ")\">" + std::string(axis_name(v.v)) +
         (v.sv < 0 ? " (cm, growing downwards)" : " (cm)") + "</text>\n";
}

// An id suffix so that several pictures inlined in one HTML page keep their clip paths apart.
std::string picture_uid(const std::string& title, const std::string& stats, double width, double height) {
  std::uint32_t h = 2166136261u;
  auto hash = [&h](std::string_view sv) {
    for (unsigned char c : sv) h = (h ^ c) * 16777619u;
  };
  hash(title);
  hash(stats);
  hash(num(width) + num(height));
  return fmt("%08x", h);
}

}  // namespace svg_internal

// ==== the planner's picture ===============================================================

namespace {

using namespace svg_internal;

std::string distance_label(double metres) {
  if (!std::isfinite(metres)) return "n/a";
  if (std::abs(metres) < 1e-5) return "< 0.01 mm";
  if (std::abs(metres) < 0.001) return fmt("%.2f mm", metres * 1000.0);
  if (std::abs(metres) < 0.01) return fmt("%.1f mm", metres * 1000.0);
  return fmt("%.1f cm", metres * 100.0);
}

// Stall numbers as a short label: runs compressed ("1\u20133,5"), long lists cut to
// "first\u2026last".
std::string number_list(std::vector<int> n) {
  std::sort(n.begin(), n.end());
  std::vector<std::string> parts;
  for (size_t i = 0; i < n.size();) {
    size_t j = i;
    while (j + 1 < n.size() && n[j + 1] == n[j] + 1) ++j;
    if (j == i) parts.push_back(std::to_string(n[i]));
    else if (j == i + 1) parts.push_back(std::to_string(n[i]) + "," + std::to_string(n[j]));
    else parts.push_back(std::to_string(n[i]) + "\u2013" + std::to_string(n[j]));
    i = j + 1;
  }
  std::string s;
  for (size_t i = 0; i < parts.size(); ++i) s += (i ? "," : "") + parts[i];
  if (parts.size() > 3 && !n.empty()) s = std::to_string(n.front()) + "\u2026" + std::to_string(n.back());
  return s;
}

// ---- obstacles -----------------------------------------------------------------------------

// An obstacle's world triangles, computed once for all views.
struct ObstacleDraw {
  const Obstacle* o = nullptr;
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;
};

// Obstacles are painted behind the arm. One that lies nearer to the viewer than the arm is
// painted again after it as `outline_only`: its outline over the arm shows that the arm
// passes behind it, without hiding the arm.
void draw_obstacle(std::string& out, const View& view, const ObstacleDraw& od, const std::string& fill_colour,
                   bool outline_only) {
  const Obstacle& o = *od.o;
  const std::string name = escape(o.name);
  const std::string fill = outline_only ? "none" : fill_colour;
  const std::string cls = outline_only ? "obstacle-front" : "obstacle";
  if (o.kind == Obstacle::Kind::sphere) {
    const Vec3 c = o.pose.translation();
    if (!finite(c) || !std::isfinite(o.radius)) return;
    const Vec2 p = view.px(c);
    out += "<circle class=\"" + cls + "\" cx=\"" + num(p.x()) + "\" cy=\"" + num(p.y()) + "\" r=\"" +
           num(o.radius * view.s) + "\" fill=\"" + fill + "\" stroke=\"" + kObstacleStroke +
           "\" stroke-width=\"1\"><title>" + name + "</title></circle>\n";
    return;
  }
  std::vector<Vec2> p2;
  p2.reserve(od.vertices.size());
  for (const Vec3& p : od.vertices) p2.push_back(finite(p) ? view.px(p) : Vec2(NAN, NAN));

  if (o.kind == Obstacle::Kind::box) {
    std::vector<Vec2> pts;
    for (const Vec2& p : p2)
      if (p.allFinite()) pts.push_back(p);
    const std::vector<Vec2> hull = convex_hull(pts);
    if (hull.size() < 3) return;
    out += "<polygon class=\"" + cls + "\" points=\"" + points_attr(hull) + "\" fill=\"" + fill +
           "\" stroke=\"" + kObstacleStroke + "\" stroke-width=\"1\" stroke-linejoin=\"round\"><title>" +
           name + "</title></polygon>\n";
    return;
  }

  // Mesh (possibly non-convex): the union of its projected triangles as one path, each
  // triangle turned counter-clockwise so that the nonzero fill rule fills their union without
  // holes, then the silhouette: edges between a face turned to the viewer and one turned away
  // (or seen edge-on), and open boundary edges. Vertices are welded by position first, since
  // meshes from files often repeat them per triangle.
  std::map<std::array<double, 3>, int> weld;
  std::vector<int> id(od.vertices.size());
  for (size_t i = 0; i < od.vertices.size(); ++i) {
    const Vec3& p = od.vertices[i];
    auto [it, inserted] = weld.emplace(std::array<double, 3>{p.x(), p.y(), p.z()}, static_cast<int>(i));
    id[i] = it->second;
  }
  const double area_eps = 1e-6;  // px^2: below this a face is seen edge-on
  std::string area;
  // edge (a < b) -> facing signs seen: bit 0 positive, bit 1 negative, bit 2 edge-on; count
  struct EdgeInfo {
    int signs = 0;
    int faces = 0;
  };
  std::map<std::pair<int, int>, EdgeInfo> edges;
  for (const auto& t : od.triangles) {
    bool ok = true;
    for (int k = 0; k < 3; ++k)
      if (t[k] < 0 || t[k] >= static_cast<int>(p2.size()) || !p2[t[k]].allFinite()) ok = false;
    if (!ok) continue;
    const Vec2 &a = p2[t[0]], &b = p2[t[1]], &c = p2[t[2]];
    const double signed_area = cross2(a, b, c);  // which way the face is turned, seen from the viewer
    const int sign = signed_area > area_eps ? 1 : signed_area < -area_eps ? 2 : 4;
    if (sign != 4) {
      const Vec2& second = signed_area > 0 ? b : c;
      const Vec2& third = signed_area > 0 ? c : b;
      path_cmd(area, 'M', a.x(), a.y());
      path_cmd(area, 'L', second.x(), second.y());
      path_cmd(area, 'L', third.x(), third.y());
      area += 'Z';
    }
    for (int k = 0; k < 3; ++k) {
      int i0 = id[t[k]], i1 = id[t[(k + 1) % 3]];
      if (i0 == i1) continue;
      if (i0 > i1) std::swap(i0, i1);
      EdgeInfo& e = edges[{i0, i1}];
      e.signs |= sign;
      e.faces += 1;
    }
  }
  if (area.empty()) return;
  std::string outline;
  for (const auto& [key, e] : edges) {
    const bool silhouette = e.faces == 1 || (e.signs != 1 && e.signs != 2 && e.signs != 4);
    if (!silhouette) continue;
    const Vec2 &a = p2[key.first], &b = p2[key.second];
    path_cmd(outline, 'M', a.x(), a.y());
    path_cmd(outline, 'L', b.x(), b.y());
  }
  out += "<g class=\"" + cls + "\"><title>" + name + "</title>";
  if (!outline_only)
    out += "<path d=\"" + area + "\" fill=\"" + fill + "\" fill-rule=\"nonzero\" stroke=\"none\"/>";
  if (!outline.empty())
    out += "<path d=\"" + outline + "\" fill=\"none\" stroke=\"" + kObstacleStroke +
           "\" stroke-width=\"1\" stroke-linecap=\"round\"/>";
  out += "</g>\n";
}

// ---- what is drawn ------------------------------------------------------------------------

// How strongly the postures are drawn: the end at full strength, the start faint, the
// waypoints fainter still (legend_items and draw_legend use the same).
constexpr double kStartOpacity = 0.45, kWaypointOpacity = 0.3;

struct StallDraw {
  Vec3 p;
  int number;
};

// Everything the picture shows, in world coordinates, computed once for all views.
struct Picture {
  std::vector<PostureDraw> postures;  // start, waypoints, end
  std::vector<Vec3> trace;            // the end effector's
  std::vector<StallDraw> stalls;      // where the end effector was at each stall
  std::vector<ObstacleDraw> obstacles;
  std::vector<SvgTarget> targets;
};

// The postures of the result that fit the robot; else its start, else its neutral posture.
std::vector<VecX> drawable_path(const Robot& robot, const PlanProblem& problem, const PlanResult& result) {
  const int ndof = robot.model.num_dof();
  std::vector<VecX> path;
  for (const VecX& q : result.path)
    if (q.size() == ndof) path.push_back(q);
  if (path.empty()) {
    if (problem.start.size() == ndof) path.push_back(problem.start);
    else if (robot.neutral.size() == ndof) path.push_back(robot.neutral);
  }
  return path;
}

// The postures drawn: start, `waypoints` evenly spaced ones in between, end; coloured along
// the ramp, the waypoints translucent.
std::vector<PostureDraw> posture_draws(const KinematicModel& model, KinematicData& kin, const std::vector<VecX>& path,
                                       int waypoints) {
  std::vector<size_t> drawn;
  if (!path.empty()) {
    const size_t n = path.size();
    drawn.push_back(0);
    const int k = std::max(0, waypoints);
    for (int j = 1; j <= k; ++j) {
      const size_t i = static_cast<size_t>(std::llround(static_cast<double>(j) * (n - 1) / (k + 1)));
      if (i > drawn.back() && i < n - 1) drawn.push_back(i);
    }
    if (n > 1) drawn.push_back(n - 1);
  }
  std::vector<PostureDraw> postures;
  for (size_t m = 0; m < drawn.size(); ++m) {
    const VecX& q = path[drawn[m]];
    if (!q.allFinite()) continue;
    forward_kinematics(model, kin, q);
    PostureDraw pd;
    pd.frames = kin.frames;
    const double t = drawn.size() > 1 ? static_cast<double>(m) / (drawn.size() - 1) : 0.0;
    pd.colour = ramp(t);
    const bool is_start = m == 0, is_end = m + 1 == drawn.size() && drawn.size() > 1;
    pd.role = is_start ? "start" : is_end ? "end" : "waypoint";
    pd.opacity = is_end || drawn.size() == 1 ? 1.0 : is_start ? kStartOpacity : kWaypointOpacity;
    postures.push_back(std::move(pd));
  }
  return postures;
}

// The hand's true trace: segments between far-apart waypoints (RRT-Connect) are curves. When
// the path cannot be replayed, the result's own end-effector points.
std::vector<Vec3> hand_trace(const CollisionModel& world, const std::vector<VecX>& path, const PlanResult& result,
                             int ee) {
  const KinematicModel& model = world.kinematics();
  std::vector<Vec3> trace;
  bool path_ok = !path.empty();
  for (const VecX& q : path)
    if (q.size() != model.num_dof() || !q.allFinite()) path_ok = false;
  if (path_ok) {
    for (const Vec3& p : end_effector_trace(world, path, ee, 0.005))
      if (finite(p)) trace.push_back(p);
  } else {
    for (const Vec3& p : result.end_effector)
      if (finite(p)) trace.push_back(p);
  }
  return trace;
}

// The end effector at each stall, numbered from 1 (stalls at unusable postures are skipped).
std::vector<StallDraw> stall_draws(const KinematicModel& model, KinematicData& kin, int ee, const PlanResult& result) {
  auto ee_position = [&](const VecX& q) -> Vec3 {
    if (q.size() != model.num_dof() || !q.allFinite() || ee < 0) return Vec3::Constant(NAN);
    forward_kinematics(model, kin, q);
    return kin.frames[ee].p;
  };
  std::vector<StallDraw> stalls;
  for (size_t i = 0; i < result.stalls.size(); ++i) {
    const Vec3 p = ee_position(result.stalls[i].posture);
    if (finite(p)) stalls.push_back({p, static_cast<int>(i) + 1});
  }
  return stalls;
}

std::vector<ObstacleDraw> obstacle_draws(const Scene& scene) {
  std::vector<ObstacleDraw> obstacles;
  for (const Obstacle& o : scene.obstacles) {
    ObstacleDraw od;
    od.o = &o;
    if (o.kind != Obstacle::Kind::sphere) drawn_obstacle_triangles(o, od.vertices, od.triangles);
    obstacles.push_back(std::move(od));
  }
  return obstacles;
}

// The options' targets, else the problem's own; finite ones only, tolerances >= 0.
std::vector<SvgTarget> picture_targets(const PlanProblem& problem, const SvgOptions& options) {
  std::vector<SvgTarget> targets = options.targets;
  if (targets.empty() && finite(problem.goal.target)) {
    SvgTarget t;
    t.point = problem.goal.target;
    t.tolerance = problem.goal.kind == GoalKind::reach ? problem.goal.tolerance : 0.0;
    targets.push_back(t);
  }
  targets.erase(std::remove_if(targets.begin(), targets.end(), [](const SvgTarget& t) { return !finite(t.point); }),
                targets.end());
  for (SvgTarget& t : targets) t.tolerance = std::isfinite(t.tolerance) ? std::max(t.tolerance, 0.0) : 0.0;
  return targets;
}

Picture what_is_drawn(const CollisionModel& world, const PlanProblem& problem, const PlanResult& result,
                      const SvgOptions& options, int ee) {
  const Robot& robot = world.robot();
  KinematicData kin(robot.model);
  const std::vector<VecX> path = drawable_path(robot, problem, result);
  Picture p;
  p.postures = posture_draws(robot.model, kin, path, options.waypoints);
  p.trace = hand_trace(world, path, result, ee);
  p.stalls = stall_draws(robot.model, kin, ee, result);
  p.obstacles = obstacle_draws(world.scene());
  p.targets = picture_targets(problem, options);
  return p;
}

// ---- the world window ---------------------------------------------------------------------

// Everything the motion concerns: the arm at every drawn posture, the trace, the targets (and
// the eyes of a look), the stalls, the robot's base.
Box3 focus_box(const Robot& robot, const Picture& picture) {
  Box3 focus;
  for (const PostureDraw& pd : picture.postures) add_posture(focus, robot, pd.frames);
  for (const Vec3& p : picture.trace) focus.add(p);
  for (const SvgTarget& t : picture.targets) {
    focus.add(t.point, t.tolerance);
    if (t.gaze) focus.add(t.eyes);
  }
  for (const StallDraw& sd : picture.stalls) focus.add(sd.p);
  focus.add(robot.model.base().translation());
  return focus;
}

// The part of the world the views show: the focus is always in view; obstacles are added, but
// a huge one (a floor, a wall) is cut at 30 % of the motion's size beyond, so that it cannot
// shrink the arm to a speck. The panels clip their content to the frame.
Box3 world_window(const Box3& focus, const std::vector<ObstacleDraw>& obstacles) {
  Box3 all = focus;
  for (const ObstacleDraw& od : obstacles) {
    if (od.o->kind == Obstacle::Kind::sphere) all.add(od.o->pose.translation(), od.o->radius);
    for (const Vec3& p : od.vertices) all.add(p);
  }
  if (all.empty()) all.add(Vec3::Zero(), 0.05);
  Box3 window = all;
  if (!focus.empty()) {
    const double grow = std::max(0.3 * (focus.hi - focus.lo).maxCoeff(), 0.05);
    window.lo = all.lo.cwiseMax(focus.lo - Vec3::Constant(grow));
    window.hi = all.hi.cwiseMin(focus.hi + Vec3::Constant(grow));
  }
  return window;
}

// ---- views ---------------------------------------------------------------------------------

// One top view for a planar robot (x-y, the design paper's figures); three orthographic views
// otherwise: a body's sagittal, frontal and top views (body_views, following its facing), or a
// robot's x-z, y-z and top views (axis_views).
std::vector<View> choose_views(const Robot& robot) {
  if (robot.planar) return {make_view("top", "top view (x\u2013y)", Vec3::UnitX(), Vec3::UnitY())};
  return is_body(robot) ? body_views(body_facing(robot)) : axis_views();
}

// The line under the title: status, iterations, step, tasks or the final distance or gaze,
// stalls, planner.
std::string stats_line(const KinematicModel& model, const PlanProblem& problem, const PlanResult& result) {
  std::string stats = "status: " + to_string(result.status) + "  \u00b7  " + std::to_string(result.iterations) +
                      " iterations";
  if (result.step > 0.0) {  // SOO runs; RRT-Connect has no step
    stats += "  \u00b7  step " + fmt("%.4g", result.step);
    bool all_revolute = true;
    for (int j = 0; j < model.num_frames(); ++j)
      if (model.joint(j).type == JointType::prismatic) all_revolute = false;
    if (all_revolute) stats += " rad";
  }
  if (result.tasks.size() > 1) {
    int reached = 0;
    for (const TaskOutcome& t : result.tasks) reached += t.attempted && t.status == PlanStatus::reached;
    stats += "  \u00b7  " + std::to_string(reached) + " of " + std::to_string(result.tasks.size()) + " tasks done";
  } else if (problem.goal.kind == GoalKind::look) {
    stats += "  \u00b7  gaze " + fmt("%.3g", result.final_angle * 180.0 / pi) + " deg off the target";
  } else {
    stats += "  \u00b7  final distance " + distance_label(result.final_distance);
  }
  if (!result.stalls.empty())
    stats += "  \u00b7  " + std::to_string(result.stalls.size()) + (result.stalls.size() == 1 ? " stall" : " stalls");
  if (!result.planner.empty()) stats += "  \u00b7  planner " + result.planner;
  return stats;
}

// ---- legend --------------------------------------------------------------------------------

std::vector<LegendItem> legend_items(const Picture& picture) {
  const std::vector<SvgTarget>& targets = picture.targets;
  const bool has_target = !targets.empty();
  const double tolerance = has_target ? targets.front().tolerance : 0.0;
  const bool any_gaze = std::any_of(targets.begin(), targets.end(), [](const SvgTarget& t) { return t.gaze; });
  std::vector<LegendItem> legend = {{"start", "start posture"}, {"waypoint", "waypoints"}, {"end", "end posture"},
                                    {"trace", "end-effector path"}};
  if (has_target)
    legend.push_back({"target", targets.size() > 1 ? std::string("targets") + (any_gaze ? " (dashed: line of sight)" : "")
                                                   : tolerance > 0.0 ? "target (tolerance " + distance_label(tolerance) + ")"
                                                   : any_gaze        ? "look target, line of sight"
                                                                     : "target"});
  if (!picture.stalls.empty()) legend.push_back({"stall", "stall (local minimum), numbered"});
  if (!picture.obstacles.empty()) legend.push_back({"obstacle", "obstacle"});
  return legend;
}

// ---- emitting ------------------------------------------------------------------------------

// The order the obstacles are painted in (farthest first, by the depth of their bounding
// box's centre) and which lie nearer to the viewer than the arm.
struct SceneOrder {
  std::vector<std::pair<double, size_t>> order;  // depth, obstacle
  std::vector<bool> in_front;
};

// The scene, farthest obstacle first, shaded by depth.
SceneOrder draw_scene(std::string& out, const View& v, const std::vector<ObstacleDraw>& obstacles, const Box3& focus,
                      bool planar) {
  SceneOrder so;
  so.in_front.assign(obstacles.size(), false);
  const double arm_depth = v.depth(0.5 * (focus.lo + focus.hi));
  for (size_t i = 0; i < obstacles.size(); ++i) {
    Box3 b;
    if (obstacles[i].o->kind == Obstacle::Kind::sphere) b.add(obstacles[i].o->pose.translation());
    for (const Vec3& p : obstacles[i].vertices) b.add(p);
    const double d = b.empty() ? 0.0 : v.depth(0.5 * (b.lo + b.hi));
    so.in_front[i] = !planar && !focus.empty() && d > arm_depth + 1e-6;
    so.order.emplace_back(d, i);
  }
  std::stable_sort(so.order.begin(), so.order.end());
  const double dmin = so.order.empty() ? 0.0 : so.order.front().first;
  const double dmax = so.order.empty() ? 0.0 : so.order.back().first;
  for (const auto& [d, i] : so.order) {
    // Depth shading: far obstacles darker. A CAD part with its own colour keeps it (mixed a
    // third of the way to the neutral grey, so that the body stays the picture's subject).
    const double t = dmax - dmin > 1e-6 ? (d - dmin) / (dmax - dmin) : 1.0;
    std::string fill = dmax - dmin > 1e-6 ? hex(mix(kObstacleFar, kObstacleNear, t)) : kObstacleFill;
    if (const auto& c = obstacles[i].o->color) {
      const Rgb own = mix(Rgb{(*c)[0], (*c)[1], (*c)[2]}, kObstacleNear, 0.35);
      fill = hex(mix(Rgb{0.8 * own.r, 0.8 * own.g, 0.8 * own.b}, own, t));
    }
    draw_obstacle(out, v, obstacles[i], fill, false);
  }
  return so;
}

// The outlines of the obstacles nearer to the viewer than the arm, over it.
void draw_front_outlines(std::string& out, const View& v, const std::vector<ObstacleDraw>& obstacles, const SceneOrder& so) {
  for (const auto& [d, i] : so.order)
    if (so.in_front[i]) draw_obstacle(out, v, obstacles[i], "none", true);
}

// The robot: its base, then the arm: the start (faint), the waypoints (fainter), then the end
// posture last, strongest and on top, so that where the motion ends is never hidden.
void draw_robot(std::string& out, const View& v, const Robot& robot, const std::vector<PostureDraw>& postures) {
  {
    const Vec3 b = robot.model.base().translation();
    if (finite(b)) {
      const Vec2 p = v.px(b);
      out += "<rect class=\"base\" x=\"" + num(p.x() - 5) + "\" y=\"" + num(p.y() - 5) +
             "\" width=\"10\" height=\"10\" fill=\"#444444\"/>\n";
    }
  }
  for (const char* role : {"start", "waypoint", "end"})
    for (const PostureDraw& pd : postures)
      if (pd.role == role) draw_posture(out, v, robot, pd);
}

// The end-effector trace, points closer than half a pixel merged.
void draw_path(std::string& out, const View& v, const std::vector<Vec3>& trace) {
  if (trace.size() < 2) return;
  std::string d;
  Vec2 last(NAN, NAN);
  for (size_t i = 0; i < trace.size(); ++i) {
    const Vec2 p = v.px(trace[i]);
    if (i > 0 && i + 1 < trace.size() && (p - last).norm() < 0.5) continue;
    path_cmd(d, d.empty() ? 'M' : 'L', p.x(), p.y());
    last = p;
  }
  out += "<path class=\"trace\" d=\"" + d + "\" fill=\"none\" stroke=\"" + kTraceColour +
         "\" stroke-width=\"1.4\" stroke-linejoin=\"round\" stroke-linecap=\"round\"/>\n";
}

// The size of the target labels and the stall labels (px).
constexpr double kTargetLabelFont = 10.0, kStallLabelFont = 12.0;

// Each target: the cross, the tolerance circle, a look's line of sight, the label: beside the
// cross, inside the frame (flipped to the left or above near the right or bottom edge) and
// clear of the other labels; the places the labels took are added to `taken`.
void draw_targets(std::string& out, const View& v, const std::vector<SvgTarget>& targets, std::vector<Rect>& taken) {
  for (const SvgTarget& t : targets) {
    const Vec2 p = v.px(t.point);
    const double r = t.tolerance * v.s, a = 7.0;
    out += "<g class=\"target\">";
    if (t.gaze) {
      const Vec2 e = v.px(t.eyes);
      out += "<line class=\"gaze\" x1=\"" + num(e.x()) + "\" y1=\"" + num(e.y()) + "\" x2=\"" + num(p.x()) + "\" y2=\"" +
             num(p.y()) + "\" stroke=\"" + kTargetColour + "\" stroke-width=\"1.2\" stroke-dasharray=\"6,3\"/>";
    }
    if (r > 0.0)
      out += "<circle class=\"target-tol\" cx=\"" + num(p.x()) + "\" cy=\"" + num(p.y()) + "\" r=\"" + num(r) +
             "\" fill=\"" + kTargetColour + "\" fill-opacity=\"0.15\" stroke=\"" + kTargetColour +
             "\" stroke-width=\"1.2\" stroke-dasharray=\"3,2\"/>";
    out += "<path d=\"M" + num(p.x() - a) + "," + num(p.y() - a) + "L" + num(p.x() + a) + "," + num(p.y() + a) + "M" +
           num(p.x() - a) + "," + num(p.y() + a) + "L" + num(p.x() + a) + "," + num(p.y() - a) + "\" stroke=\"" +
           kTargetColour + "\" stroke-width=\"2.2\" stroke-linecap=\"round\"/>";
    if (!t.label.empty()) {
      const double w = text_width(t.label, kTargetLabelFont), h = kTargetLabelFont + 2;
      const Rect r = place_label(v, p, w, h, a + 2, taken);
      taken.push_back(r);
      out += "<text class=\"target-label\" x=\"" + num(r.x0) + "\" y=\"" + num(r.y1 - 3) + "\" font-size=\"" +
             num(kTargetLabelFont) + "\" fill=\"" + kTargetColour +
             "\" stroke=\"#ffffff\" stroke-width=\"3\" stroke-linejoin=\"round\" paint-order=\"stroke\">" +
             escape(t.label) + "</text>";
    }
    out += "</g>\n";
  }
}

// The stalls: stalls that fall on (nearly) the same spot in this view share one marker, whose
// label lists their numbers; labels go where they overlap no other label (`taken`, the
// targets' labels first) and stay inside the frame.
void draw_stalls(std::string& out, const View& v, const std::vector<StallDraw>& stalls, std::vector<Rect>& taken) {
  struct Group {
    Vec2 p;
    std::vector<int> numbers;
  };
  std::vector<Group> groups;
  for (const StallDraw& sd : stalls) {
    const Vec2 p = v.px(sd.p);
    bool merged = false;
    for (Group& g : groups)
      if ((g.p - p).norm() < 10.0) {
        g.numbers.push_back(sd.number);
        merged = true;
        break;
      }
    if (!merged) groups.push_back({p, {sd.number}});
  }
  for (const Group& g : groups) {
    out += "<g class=\"stall\"><circle cx=\"" + num(g.p.x()) + "\" cy=\"" + num(g.p.y()) + "\" r=\"5.5\" fill=\"" +
           kStallColour + "\" fill-opacity=\"0.25\" stroke=\"" + kStallColour + "\" stroke-width=\"1.8\"/>";
    const std::string label = number_list(g.numbers);
    const double lw = text_width(label, kStallLabelFont) * 1.1, lh = kStallLabelFont;
    const Rect best = place_label(v, g.p, lw, lh, 8, taken);
    taken.push_back(best);
    out += "<text class=\"stall-label\" x=\"" + num(best.x0) + "\" y=\"" + num(best.y1 - 1) + "\" font-size=\"" +
           num(kStallLabelFont) + "\" font-weight=\"bold\" fill=\"" + kStallColour +
           "\" stroke=\"#ffffff\" stroke-width=\"3\" stroke-linejoin=\"round\" paint-order=\"stroke\">" +
           escape(label) + "</text></g>\n";
  }
}

// One view, back to front: header, grid, scene, robot, the outlines of obstacles in front of
// it, path, targets, stalls (clipped to the frame), then the frame and its axes.
void draw_view(std::string& out, const View& v, const Robot& robot, const Picture& picture, const Box3& focus,
               double tick, const std::string& uid) {
  out += "<g class=\"view\" id=\"view-" + v.key + "\">\n";
  draw_view_header(out, v, tick);
  out += "<g clip-path=\"url(#clip-" + v.key + "-" + uid + ")\">\n";
  draw_grid(out, v, tick);
  const SceneOrder so = draw_scene(out, v, picture.obstacles, focus, robot.planar);
  draw_robot(out, v, robot, picture.postures);
  draw_front_outlines(out, v, picture.obstacles, so);
  draw_path(out, v, picture.trace);
  std::vector<Rect> taken;  // the labels' places
  draw_targets(out, v, picture.targets, taken);
  draw_stalls(out, v, picture.stalls, taken);
  out += "</g>\n";  // clipped content
  draw_axes(out, v, tick);
  out += "</g>\n";  // view
}

// The legend: a swatch and a label per item.
void draw_legend(std::string& out, const std::vector<LegendItem>& legend, const std::vector<Placed>& placed, double legend_y) {
  out += "<g class=\"legend\" font-size=\"" + num(kLegendFont) + "\" fill=\"#222222\">\n";
  for (size_t i = 0; i < legend.size(); ++i) {
    const double lx = placed[i].x, ly = legend_y + placed[i].y, cy = ly + 9;
    const std::string& kind = legend[i].kind;
    const double x0 = lx + 2, x1 = lx + kSwatchW - 2;
    if (kind == "start" || kind == "end" || kind == "waypoint") {
      const Rgb c = kind == "start" ? kStartColour : kind == "end" ? kEndColour : kMidColour;
      const std::string fill = hex(kind == "waypoint" ? c : mix(c, kWhite, 0.30));
      const std::string line = hex(mix(c, kBlack, 0.35));
      const double opacity = kind == "waypoint" ? kWaypointOpacity : kind == "start" ? kStartOpacity : 1.0;
      out += "<g" + (opacity < 1.0 ? " opacity=\"" + fmt("%.2f", opacity) + "\"" : std::string()) + "><line x1=\"" + num(x0 + 3) + "\" y1=\"" +
             num(cy) + "\" x2=\"" + num(x1 - 3) + "\" y2=\"" + num(cy) + "\" stroke=\"" + line +
             "\" stroke-width=\"8\" stroke-linecap=\"round\"/><line x1=\"" + num(x0 + 3) + "\" y1=\"" + num(cy) +
             "\" x2=\"" + num(x1 - 3) + "\" y2=\"" + num(cy) + "\" stroke=\"" + fill +
             "\" stroke-width=\"6\" stroke-linecap=\"round\"/></g>";
    } else if (kind == "trace") {
      out += "<path d=\"M" + num(x0) + "," + num(cy + 3) + "Q" + num(0.5 * (x0 + x1)) + "," + num(cy - 7) + " " + num(x1) +
             "," + num(cy + 1) + "\" fill=\"none\" stroke=\"" + kTraceColour + "\" stroke-width=\"1.4\"/>";
    } else if (kind == "target") {
      const double cx = 0.5 * (x0 + x1), a = 5;
      out += "<circle cx=\"" + num(cx) + "\" cy=\"" + num(cy) + "\" r=\"6\" fill=\"" + kTargetColour +
             "\" fill-opacity=\"0.15\" stroke=\"" + kTargetColour + "\" stroke-width=\"1.2\" stroke-dasharray=\"3,2\"/>";
      out += "<path d=\"M" + num(cx - a) + "," + num(cy - a) + "L" + num(cx + a) + "," + num(cy + a) + "M" + num(cx - a) +
             "," + num(cy + a) + "L" + num(cx + a) + "," + num(cy - a) + "\" stroke=\"" + kTargetColour +
             "\" stroke-width=\"2\" stroke-linecap=\"round\"/>";
    } else if (kind == "stall") {
      out += "<circle cx=\"" + num(0.5 * (x0 + x1)) + "\" cy=\"" + num(cy) + "\" r=\"5.5\" fill=\"" + kStallColour +
             "\" fill-opacity=\"0.25\" stroke=\"" + kStallColour + "\" stroke-width=\"1.8\"/>";
    } else if (kind == "obstacle") {
      out += "<rect x=\"" + num(x0) + "\" y=\"" + num(cy - 6) + "\" width=\"" + num(x1 - x0) + "\" height=\"12\" fill=\"" +
             kObstacleFill + "\" stroke=\"" + kObstacleStroke + "\" stroke-width=\"1\"/>";
    }
    out += "<text x=\"" + num(lx + kSwatchW + 6) + "\" y=\"" + num(cy + 4) + "\">" + escape(legend[i].label) + "</text>\n";
  }
  out += "</g>\n";
}

}  // namespace

// The stages: what is drawn, the world window, the views and their layout, the legend, then
// the page, view by view.
std::string render_svg(const CollisionModel& world, const PlanProblem& problem, const PlanResult& result,
                       const SvgOptions& options) {
  const Robot& robot = world.robot();
  const KinematicModel& model = robot.model;
  int ee = goal_frame(model, problem.goal.frame);
  if (ee < 0 || ee >= model.num_frames()) ee = model.num_frames() - 1;

  const Picture picture = what_is_drawn(world, problem, result, options, ee);
  const Box3 focus = focus_box(robot, picture);
  const Box3 window = world_window(focus, picture.obstacles);

  std::vector<View> views = choose_views(robot);
  const Scale scale = view_scale(views, window, options.view_size_px);
  const std::string title = options.title.empty() ? robot.name : options.title;
  const std::string stats = stats_line(model, problem, result);
  const Row row = layout_views(views, window, scale);
  const double width = page_width(views, row.width, title, stats);

  const std::vector<LegendItem> legend = legend_items(picture);
  const std::vector<Placed> placed = place_legend(legend, width);
  const double legend_y = kMargin + kTitleH + row.height + 10.0;
  const double legend_h = placed.empty() ? 0.0 : placed.back().y + kLegendRowH;
  const double height = legend_y + legend_h + kMargin;
  const std::string uid = picture_uid(title, stats, width, height);

  std::string out;
  out.reserve(64 * 1024);
  draw_page_header(out, width, height, title, stats, views, uid);
  for (const View& v : views) draw_view(out, v, robot, picture, focus, scale.tick, uid);
  draw_legend(out, legend, placed, legend_y);
  out += "</svg>\n";
  return out;
}

}  // namespace manikin
