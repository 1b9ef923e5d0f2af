// SVG pictures: well-formed, one view for a planar robot and three for a spatial one, stall
// markers present, finite coordinates, the target inside the picture.
#include "manikin/render.hpp"

#include "manikin/collision.hpp"
#include "manikin/plan.hpp"
#include "manikin/robot.hpp"
#include "manikin/scene.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

namespace manikin {
namespace {

// A tiny tag-balance checker: every <name ...> is closed by </name> in order, <name .../>
// closes itself, comments and processing instructions are skipped, attribute values are
// quoted, and '&' in text and attributes starts an entity. Returns "" when the text is
// well formed, else what is wrong and where.
std::string check_tags(const std::string& s) {
  std::vector<std::string> stack;
  size_t i = 0;
  auto at = [&](size_t p) { return " at offset " + std::to_string(p); };
  auto check_amp = [&](size_t from, size_t to) -> std::string {
    static const std::regex entity("^&(amp|lt|gt|quot|apos|#[0-9]+|#x[0-9a-fA-F]+);");
    for (size_t p = from; p < to; ++p)
      if (s[p] == '&' && !std::regex_search(s.substr(p, 12), entity)) return "bare '&'" + at(p);
    return "";
  };
  while (i < s.size()) {
    const size_t lt = s.find('<', i);
    if (lt == std::string::npos) {
      if (auto e = check_amp(i, s.size()); !e.empty()) return e;
      break;
    }
    if (auto e = check_amp(i, lt); !e.empty()) return e;
    if (s.compare(lt, 4, "<!--") == 0) {
      const size_t end = s.find("-->", lt + 4);
      if (end == std::string::npos) return "unterminated comment" + at(lt);
      i = end + 3;
      continue;
    }
    if (s.compare(lt, 2, "<?") == 0) {
      const size_t end = s.find("?>", lt + 2);
      if (end == std::string::npos) return "unterminated processing instruction" + at(lt);
      i = end + 2;
      continue;
    }
    // find the tag's end, skipping quoted attribute values
    size_t p = lt + 1;
    char quote = 0;
    for (; p < s.size(); ++p) {
      if (quote) {
        if (s[p] == quote) quote = 0;
        else if (s[p] == '<') return "'<' inside an attribute value" + at(p);
      } else if (s[p] == '"' || s[p] == '\'') {
        quote = s[p];
      } else if (s[p] == '>') {
        break;
      } else if (s[p] == '<') {
        return "'<' inside a tag" + at(p);
      }
    }
    if (p >= s.size()) return "unterminated tag" + at(lt);
    const std::string tag = s.substr(lt + 1, p - lt - 1);
    if (auto e = check_amp(lt, p); !e.empty()) return e;
    const bool closing = !tag.empty() && tag[0] == '/';
    const bool self_closing = !tag.empty() && tag.back() == '/';
    const size_t name_start = closing ? 1 : 0;
    size_t name_end = name_start;
    while (name_end < tag.size() && (std::isalnum(static_cast<unsigned char>(tag[name_end])) || tag[name_end] == '-' ||
                                     tag[name_end] == ':' || tag[name_end] == '_'))
      ++name_end;
    const std::string name = tag.substr(name_start, name_end - name_start);
    if (name.empty()) return "tag without a name" + at(lt);
    if (closing) {
      if (stack.empty()) return "</" + name + "> closes nothing" + at(lt);
      if (stack.back() != name) return "</" + name + "> closes <" + stack.back() + ">" + at(lt);
      stack.pop_back();
      if (stack.empty() && s.find_first_not_of(" \n\r\t", p + 1) != std::string::npos)
        return "content after the root element" + at(p + 1);
    } else if (!self_closing) {
      if (stack.empty() && lt != s.find_first_not_of(" \n\r\t")) return "a second root element" + at(lt);
      stack.push_back(name);
    }
    i = p + 1;
  }
  if (!stack.empty()) return "<" + stack.back() + "> never closed";
  return "";
}

int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + what.size())) ++n;
  return n;
}

struct ViewBox {
  double x = 0, y = 0, w = 0, h = 0;
};
ViewBox view_box(const std::string& svg) {
  std::smatch m;
  static const std::regex re("viewBox=\"([-0-9.]+) ([-0-9.]+) ([-0-9.]+) ([-0-9.]+)\"");
  EXPECT_TRUE(std::regex_search(svg, m, re));
  if (m.empty()) return {};
  return {std::stod(m[1]), std::stod(m[2]), std::stod(m[3]), std::stod(m[4])};
}

// Every tolerance circle of the target (one per view) must lie inside the viewBox.
void expect_target_inside(const std::string& svg, int views) {
  const ViewBox vb = view_box(svg);
  EXPECT_GT(vb.w, 0);
  EXPECT_GT(vb.h, 0);
  static const std::regex re("class=\"target-tol\" cx=\"([-0-9.]+)\" cy=\"([-0-9.]+)\" r=\"([-0-9.]+)\"");
  int found = 0;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator(); ++it) {
    const double cx = std::stod((*it)[1]), cy = std::stod((*it)[2]), r = std::stod((*it)[3]);
    EXPECT_GE(cx - r, vb.x);
    EXPECT_LE(cx + r, vb.x + vb.w);
    EXPECT_GE(cy - r, vb.y);
    EXPECT_LE(cy + r, vb.y + vb.h);
    ++found;
  }
  EXPECT_EQ(found, views);
}

void expect_finite(const std::string& svg) {
  static const std::regex bad("(^|[^a-zA-Z])(nan|inf)([^a-zA-Z]|$)", std::regex::icase);
  std::smatch m;
  EXPECT_FALSE(std::regex_search(svg, m, bad)) << "non-finite number near: "
                                               << svg.substr(std::max<long>(0, m.position(0) - 40), 80);
}

void expect_well_formed(const std::string& svg) {
  EXPECT_EQ(svg.rfind("<svg", 0), 0u) << "must start with <svg";
  const size_t last = svg.find_last_not_of(" \n\r\t");
  ASSERT_NE(last, std::string::npos);
  EXPECT_EQ(svg.substr(last - 5, 6), "</svg>");
  EXPECT_NE(svg.find("xmlns=\"http://www.w3.org/2000/svg\""), std::string::npos);
  EXPECT_EQ(check_tags(svg), "");
}

// When MANIKIN_TEST_SVG_DIR is set, keep the pictures to look at.
void keep(const std::string& svg, const std::string& name) {
  if (const char* dir = std::getenv("MANIKIN_TEST_SVG_DIR")) std::ofstream(std::string(dir) + "/" + name) << svg;
}

// A hand-made result: a straight joint-space path from start to goal, one stall midway.
PlanResult make_result(const PlanProblem& problem, const VecX& goal, int n) {
  PlanResult r;
  r.planner = "soo";
  r.status = PlanStatus::reached;
  r.step = 0.08;
  r.iterations = n - 1;
  for (int i = 0; i < n; ++i) r.path.push_back(problem.start + (goal - problem.start) * (double(i) / (n - 1)));
  StallRecord st;
  st.iteration = n / 2;
  st.posture = r.path[n / 2];
  st.intervention = Intervention::Kind::set_step;
  st.source = "script";
  r.stalls.push_back(st);
  finish_result(problem, r);
  return r;
}

TEST(CheckTags, CatchesMistakes) {
  EXPECT_EQ(check_tags("<svg><g><path d=\"M0,0\"/></g></svg>"), "");
  EXPECT_NE(check_tags("<svg><g></svg>"), "");
  EXPECT_NE(check_tags("<svg><g></g>"), "");
  EXPECT_NE(check_tags("<svg><text>a & b</text></svg>"), "");
  EXPECT_EQ(check_tags("<svg><text>a &amp; b</text></svg>"), "");
  EXPECT_NE(check_tags("<svg></svg><svg></svg>"), "");
}

TEST(RenderSvg, PlanarScaraOneView) {
  Scene scene;
  scene.obstacles.push_back(make_box("block", Vec3(0.25, 0.25, 0), Vec3(0.08, 0.06, 0.05)));
  CollisionModel world(make_scara3r(0.2, 0.1, 0.2, 0.03, 0.02), Scene(scene));
  PlanProblem problem;
  problem.world = &world;
  problem.start = Vec3(0.3, 0.4, -0.5);
  problem.goal.target = Vec3(0.05, 0.4, 0);
  problem.goal.tolerance = 0.01;
  const PlanResult result = make_result(problem, Vec3(1.5, 0.3, 0.2), 30);
  ASSERT_EQ(result.end_effector.size(), result.path.size());

  SvgOptions options;
  options.waypoints = 4;
  options.title = "SCARA <20, 10, 20> & block";
  const std::string svg = render_svg(world, problem, result, options);
  keep(svg, "planar.svg");

  expect_well_formed(svg);
  expect_finite(svg);
  EXPECT_EQ(count(svg, "class=\"view\""), 1);
  EXPECT_EQ(count(svg, "class=\"stall\""), 1);
  EXPECT_NE(svg.find(">1</text>"), std::string::npos) << "stall number";
  EXPECT_EQ(count(svg, "class=\"obstacle\""), 1);
  EXPECT_EQ(count(svg, "class=\"posture "), 6) << "start, 4 waypoints, end";
  EXPECT_EQ(count(svg, "class=\"posture start\""), 1);
  EXPECT_EQ(count(svg, "class=\"posture end\""), 1);
  EXPECT_EQ(count(svg, "class=\"trace\""), 1);
  EXPECT_NE(svg.find("SCARA &lt;20, 10, 20&gt; &amp; block"), std::string::npos) << "escaped title";
  EXPECT_NE(svg.find("status: reached"), std::string::npos);
  EXPECT_NE(svg.find(" cm</text>"), std::string::npos) << "scale bar";
  expect_target_inside(svg, 1);
}

TEST(RenderSvg, SpatialArmThreeViews) {
  Scene scene;
  scene.obstacles.push_back(
      make_triangle_prism("wedge", Vec3(0.3, 0.1, -0.2), Vec3(0.5, 0.1, 0.1), Vec3(0.3, 0.1, 0.3), 0.02));
  scene.obstacles.push_back(make_sphere("ball", Vec3(0.0, 0.4, 0.2), 0.05));
  CollisionModel world(make_arm3dof(0.4, 0.3, 0.03), Scene(scene));
  PlanProblem problem;
  problem.world = &world;
  problem.start = Vec3(0.0, -0.5, 0.6);
  problem.goal.target = Vec3(0.2, 0.45, 0.25);
  const PlanResult result = make_result(problem, Vec3(0.9, 0.4, -0.6), 40);

  SvgOptions options;
  options.waypoints = 5;
  options.title = "3-DOF arm (40, 30), wedge";
  const std::string svg = render_svg(world, problem, result, options);
  keep(svg, "spatial.svg");

  expect_well_formed(svg);
  expect_finite(svg);
  EXPECT_EQ(count(svg, "class=\"view\""), 3);
  for (const char* id : {"view-top", "view-front", "view-side"}) EXPECT_NE(svg.find(id), std::string::npos) << id;
  EXPECT_EQ(count(svg, "class=\"stall\""), 3) << "one marker per view";
  EXPECT_EQ(count(svg, "class=\"obstacle\""), 6) << "two obstacles, three views";
  EXPECT_EQ(count(svg, "class=\"posture "), 3 * 7);
  expect_target_inside(svg, 3);

  // One scale for the three views: the same scale bar, of the same length in pixels.
  static const std::regex bar(
      "class=\"scale-bar\"><path d=\"M([-0-9.]+),[-0-9.]+V[-0-9.]+M[-0-9.]+,[-0-9.]+H([-0-9.]+)[^>]*/>"
      "<text[^>]*>([^<]*)</text>");
  std::vector<double> lengths;
  std::vector<std::string> labels;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), bar); it != std::sregex_iterator(); ++it) {
    lengths.push_back(std::stod((*it)[2]) - std::stod((*it)[1]));
    labels.push_back((*it)[3]);
  }
  ASSERT_EQ(lengths.size(), 3u);
  for (size_t i = 1; i < 3; ++i) {
    EXPECT_NEAR(lengths[i], lengths[0], 0.02);
    EXPECT_EQ(labels[i], labels[0]);
  }
  EXPECT_GT(lengths[0], 10.0);
}

TEST(RenderSvg, EmptyPathAndNoStallsStillValid) {
  CollisionModel world(make_scara3r(0.2, 0.2, 0.2, 0.03, 0.02), Scene{});
  PlanProblem problem;
  problem.world = &world;
  problem.start = VecX::Zero(3);
  problem.goal.target = Vec3(2.0, -1.0, 0);  // far away: still inside the picture
  PlanResult result;                    // nothing planned
  const std::string svg = render_svg(world, problem, result, {});
  expect_well_formed(svg);
  expect_finite(svg);
  EXPECT_EQ(count(svg, "class=\"view\""), 1);
  EXPECT_EQ(count(svg, "class=\"stall\""), 0);
  EXPECT_EQ(count(svg, "class=\"posture start\""), 1) << "the start posture is drawn";
  expect_target_inside(svg, 1);
}

TEST(RenderSvg, ShortPathDrawsEachPostureOnce) {
  CollisionModel world(make_scara3r(0.2, 0.2, 0.2, 0.03, 0.02), Scene{});
  PlanProblem problem;
  problem.world = &world;
  problem.start = VecX::Zero(3);
  problem.goal.target = Vec3(0.3, 0.3, 0);
  const PlanResult result = make_result(problem, Vec3(0.5, 0.5, 0.5), 3);
  SvgOptions options;
  options.waypoints = 12;
  const std::string svg = render_svg(world, problem, result, options);
  expect_well_formed(svg);
  EXPECT_EQ(count(svg, "class=\"posture "), 3);
}

TEST(RenderSvg, NonFiniteInputDoesNotLeak) {
  CollisionModel world(make_arm3dof(0.4, 0.3, 0.03), Scene{});
  PlanProblem problem;
  problem.world = &world;
  problem.start = VecX::Zero(3);
  problem.goal.target = Vec3(0.3, 0.3, 0.3);
  PlanResult result;
  result.path = {VecX::Zero(3), Vec3(0.1, NAN, 0.0), Vec3(0.2, 0.1, 0.0)};
  result.end_effector = {Vec3(0.7, 0, 0), Vec3(NAN, 0, 0), Vec3(0.6, 0.1, 0)};
  result.final_distance = NAN;
  StallRecord st;
  st.posture = Vec3(INFINITY, 0, 0);
  result.stalls.push_back(st);
  const std::string svg = render_svg(world, problem, result, {});
  expect_well_formed(svg);
  expect_finite(svg);
}

}  // namespace
}  // namespace manikin
