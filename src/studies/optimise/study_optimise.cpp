// NSGA-II over a study's design parameters (study_optimise.hpp, docs/study.md).
//
// pagmo does the evolution (NSGA-II: Deb et al. 2002, IEEE TEC 6(2):182-197), the
// constraint handling (unconstrain, "death penalty"), the non-dominated sorting and the
// hypervolume; what is ours is the problem: a design's fitness is the study's members
// evaluated at it (in parallel) and summarised as the report summarises a grid's design.
#include "manikin/study_optimise.hpp"

#include "manikin/study.hpp"

#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/nsga2.hpp>
#include <pagmo/bfe.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/problems/unconstrain.hpp>
#include <pagmo/utils/hypervolume.hpp>
#include <pagmo/utils/multi_objective.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>

namespace manikin {

namespace {

bool maximised(const std::string& name) {
  if (name.rfind("maximise ", 0) == 0) return true;
  if (name.rfind("minimise ", 0) == 0) return false;
  for (const auto& [n, max] : study_objective_names())
    if (n == name) return max;
  throw std::invalid_argument("unknown objective '" + name + "'");
}

// The shared state of the problem's copies (pagmo copies the problem into the population).
struct Shared {
  const DesignStudy* study = nullptr;
  StudyDatabase* db = nullptr;
  OptimiseOptions options;
  std::mutex mu;
  std::map<std::string, size_t> index;   // levels text -> evaluated design
  std::vector<DesignSummary> evaluated;
  std::vector<std::vector<std::string>> points;
  size_t calls = 0, units = 0, budget = 0;

  // Every member at each of these designs' levels (levels, their text), the designs committed
  // to the database as `first_id`, `first_id` + 1, ...: all their member x design units in
  // parallel at once, so that a slow member of one design does not leave the cores idle.
  std::vector<DesignSummary> evaluate_designs(const std::vector<std::pair<std::vector<std::string>, std::string>>& designs,
                                              int first_id) {
    const size_t nm = study->members.size(), nd = designs.size();
    std::vector<Scenario> scenarios;
    for (const auto& d : designs) scenarios.push_back(design_scenario(*study, d.first));
    std::vector<std::vector<std::vector<StudyRow>>> rows(nd, std::vector<std::vector<StudyRow>>(nm));
    parallel_for(
        nd * nm,
        [&](size_t u) {
          const size_t d = u / nm, m = u % nm;
          StudyUnitResult r =
              run_study_unit(*study, scenarios[d], designs[d].first, {first_id + static_cast<int>(d), static_cast<int>(m)});
          db->commit(r, designs[d].first);
          rows[d][m] = std::move(r.rows);
        },
        options.threads);
    std::vector<DesignSummary> out;
    for (size_t d = 0; d < nd; ++d) {
      std::vector<StudyRow> all;
      for (auto& r : rows[d]) all.insert(all.end(), r.begin(), r.end());
      const int id = first_id + static_cast<int>(d);
      std::vector<std::vector<std::string>> pts(static_cast<size_t>(id) + 1);
      pts.back() = designs[d].first;
      const std::vector<DesignSummary> sum = summarise_designs(*study, pts, all);
      DesignSummary s = sum.empty() ? DesignSummary{} : sum.front();
      s.design = id;
      s.levels = designs[d].first;
      s.values = designs[d].second;
      out.push_back(std::move(s));
    }
    return out;
  }

  // The designs of a batch of decision vectors (pagmo's, n values each) not evaluated yet,
  // evaluated together and numbered in the batch's order: what evaluating them one by one in
  // that order would give.
  void evaluate_batch(const std::vector<double>& dvs, size_t n) {
    std::vector<std::pair<std::vector<std::string>, std::string>> pending;
    int first_id = 0;
    {
      std::lock_guard<std::mutex> lock(mu);
      for (size_t i = 0; n > 0 && (i + 1) * n <= dvs.size(); ++i) {
        const std::vector<std::string> levels =
            design_levels(*study, std::vector<double>(dvs.begin() + static_cast<long>(i * n), dvs.begin() + static_cast<long>((i + 1) * n)));
        const std::string key = design_values_text(*study, levels);
        if (index.count(key) || std::any_of(pending.begin(), pending.end(), [&](const auto& t) { return t.second == key; }))
          continue;
        pending.emplace_back(levels, key);
      }
      first_id = static_cast<int>(points.size());
    }
    if (pending.empty()) return;
    const std::vector<DesignSummary> done = evaluate_designs(pending, first_id);
    std::lock_guard<std::mutex> lock(mu);
    for (size_t k = 0; k < done.size(); ++k) {
      index[pending[k].second] = evaluated.size();
      evaluated.push_back(done[k]);
      points.push_back(pending[k].first);
      units += study->members.size();
      if (options.progress) {
        std::ostringstream what;
        what << pending[k].second << ": " << done[k].members_reaching << "/" << done[k].members << " reach, worst RULA "
             << done[k].rula_worst;
        options.progress(evaluated.size(), budget, what.str());
      }
    }
  }

  // The design at x: from the batch evaluated before, or evaluated now.
  DesignSummary design(const std::vector<double>& x) {
    const std::string key = design_values_text(*study, design_levels(*study, x));
    {
      std::lock_guard<std::mutex> lock(mu);
      ++calls;
      if (auto it = index.find(key); it != index.end()) return evaluated[it->second];
    }
    evaluate_batch(x, x.size());
    std::lock_guard<std::mutex> lock(mu);
    return evaluated[index.at(key)];
  }
};

// pagmo's user-defined batch evaluator: the decision vectors of a whole population (the first
// one, then each generation's offspring) evaluated together (Shared::evaluate_batch), then
// their fitnesses read one by one in pagmo's order.
struct DesignBatchEvaluator {
  std::shared_ptr<Shared> shared;

  pagmo::vector_double operator()(const pagmo::problem& p, const pagmo::vector_double& dvs) const {
    const auto n = p.get_nx();
    shared->evaluate_batch(dvs, n);
    pagmo::vector_double out;
    out.reserve(dvs.size() / n * p.get_nf());
    for (pagmo::vector_double::size_type i = 0; i + n <= dvs.size(); i += n) {
      const pagmo::vector_double f = p.fitness(pagmo::vector_double(dvs.begin() + static_cast<long>(i), dvs.begin() + static_cast<long>(i + n)));
      out.insert(out.end(), f.begin(), f.end());
    }
    return out;
  }
  std::string get_name() const { return "manikin: a population's designs, every member, in parallel"; }
};

// pagmo's user-defined problem: minimise every objective (maximised ones negated); the
// constraints as inequalities g(x) <= 0.
struct DesignProblem {
  std::shared_ptr<Shared> shared;

  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    const DesignSummary d = shared->design(x);
    const DesignStudy& st = *shared->study;
    pagmo::vector_double f;
    for (const std::string& n : st.optimise.objectives) {
      const double v = design_objective(st, d, n);
      f.push_back(maximised(n) ? -v : v);
    }
    for (const auto& c : st.optimise.constraints) {
      const double v = design_objective(st, d, c.objective);
      f.push_back(c.at_least ? c.bound - v : v - c.bound);
    }
    return f;
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    pagmo::vector_double lo, hi;
    for (const StudyParameter& p : shared->study->parameters) {
      lo.push_back(p.from);
      hi.push_back(p.to);
    }
    return {lo, hi};
  }
  pagmo::vector_double::size_type get_nobj() const { return shared->study->optimise.objectives.size(); }
  pagmo::vector_double::size_type get_nic() const { return shared->study->optimise.constraints.size(); }
  std::string get_name() const { return "manikin design study " + shared->study->name; }
};

std::string level_text(double v) {
  std::ostringstream o;
  o.precision(10);
  o << v;
  return o.str();
}

// Each objective as a share of its range, 1 the best: for the hypervolume.
std::vector<double> normalised(const DesignStudy& st, const DesignSummary& d, double path_worst) {
  std::vector<double> v;
  for (const std::string& n : st.optimise.objectives) {
    const double x = design_objective(st, d, n);
    const StudyParameter* param = nullptr;
    for (const StudyParameter& p : st.parameters)
      if (n.size() > 9 && p.name == n.substr(9)) param = &p;
    if (param) {
      const double t = std::clamp((x - param->from) / (param->to - param->from), 0.0, 1.0);
      v.push_back(maximised(n) ? t : 1.0 - t);
    } else if (n == "rula_worst" || n == "rula_mean") v.push_back((7.0 - x) / 6.0);
    else if (n == "hand_path_mean") v.push_back(path_worst > 0 ? std::clamp(1.0 - x / path_worst, 0.0, 1.0) : 0.0);
    else v.push_back(std::clamp(x / 100.0, 0.0, 1.0));
  }
  return v;
}

}  // namespace

double design_objective(const DesignStudy& st, const DesignSummary& d, const std::string& n) {
  if (n.rfind("maximise ", 0) == 0 || n.rfind("minimise ", 0) == 0) {
    const std::string param = n.substr(9);
    for (size_t i = 0; i < st.parameters.size() && i < d.levels.size(); ++i)
      if (st.parameters[i].name == param) return std::stod(d.levels[i]);
    throw std::invalid_argument("objective '" + n + "': no such parameter at this design");
  }
  if (n == "reach_share") return d.reach_share;
  if (n == "acceptable_share") return d.acceptable_share;
  if (n == "rula_worst") return d.rula_worst > 0 ? d.rula_worst : 7.0;
  if (n == "rula_mean") return std::isfinite(d.rula_mean) ? d.rula_mean : 7.0;
  if (n == "min_remaining_force") return std::isfinite(d.min_remaining_force) ? d.min_remaining_force : 100.0;
  if (n == "visible_share") return std::isfinite(d.visible_share) ? d.visible_share : 0.0;
  if (n == "hand_path_mean") return std::isfinite(d.hand_path_mean) ? d.hand_path_mean : 10.0;
  throw std::invalid_argument("unknown objective '" + n + "'");
}

bool design_feasible(const DesignStudy& st, const DesignSummary& d) {
  for (const auto& c : st.optimise.constraints) {
    const double v = design_objective(st, d, c.objective);
    if (c.at_least ? v < c.bound : v > c.bound) return false;
  }
  return true;
}

std::vector<std::string> design_levels(const DesignStudy& st, const std::vector<double>& x) {
  std::vector<std::string> levels;
  for (size_t i = 0; i < st.parameters.size(); ++i) {
    const StudyParameter& p = st.parameters[i];
    const double q = (p.to - p.from) / 1000.0;
    const double v = std::clamp(p.from + std::round((x.at(i) - p.from) / q) * q, p.from, p.to);
    levels.push_back(level_text(std::round(v * 1e6) / 1e6));
  }
  return levels;
}

std::vector<size_t> pareto_set(const DesignStudy& st, const std::vector<DesignSummary>& designs) {
  std::vector<size_t> feasible;
  std::vector<pagmo::vector_double> f;
  for (size_t i = 0; i < designs.size(); ++i) {
    if (!design_feasible(st, designs[i])) continue;
    pagmo::vector_double v;
    for (const std::string& n : st.optimise.objectives) v.push_back(maximised(n) ? -design_objective(st, designs[i], n) : design_objective(st, designs[i], n));
    feasible.push_back(i);
    f.push_back(v);
  }
  if (f.size() < 2) return feasible;
  const auto fronts = std::get<0>(pagmo::fast_non_dominated_sorting(f));
  std::vector<size_t> out;
  std::map<std::vector<double>, bool> seen;  // equal objective vectors: the first design only
  for (auto k : fronts.front())
    if (!seen[f[k]]) {
      seen[f[k]] = true;
      out.push_back(feasible[k]);
    }
  std::sort(out.begin(), out.end(), [&](size_t a, size_t b) {
    return design_objective(st, designs[a], st.optimise.objectives[0]) < design_objective(st, designs[b], st.optimise.objectives[0]);
  });
  return out;
}

double pareto_hypervolume(const DesignStudy& st, const std::vector<DesignSummary>& designs, const std::vector<size_t>& set) {
  if (set.empty()) return 0.0;
  double path_worst = 0;
  for (const DesignSummary& d : designs)
    if (std::isfinite(d.hand_path_mean)) path_worst = std::max(path_worst, 1.1 * d.hand_path_mean);
  std::vector<pagmo::vector_double> pts;
  for (size_t i : set) {
    pagmo::vector_double v = normalised(st, designs[i], path_worst);
    for (double& x : v) x = 1.0 - x;  // pagmo minimises, reference point (1, ..., 1)
    pts.push_back(v);
  }
  const pagmo::hypervolume hv(pts, false);
  return hv.compute(pagmo::vector_double(st.optimise.objectives.size(), 1.0));
}

OptimiseResult optimise_design_study(const DesignStudy& st, const std::string& out_dir, const OptimiseOptions& options) {
  if (!st.optimise.given) throw InputError(st.file, 0, 0, "the study has no 'optimise:' section (docs/study-format.md)");
  const auto t0 = std::chrono::steady_clock::now();
  StudyDatabase db(st, out_dir, false);
  auto shared = std::make_shared<Shared>();
  shared->study = &st;
  shared->db = &db;
  shared->options = options;
  const int gens = st.optimise.generations, np = st.optimise.population;
  shared->budget = static_cast<size_t>(np) * static_cast<size_t>(gens + 1);

  pagmo::problem prob{DesignProblem{shared}};
  if (!st.optimise.constraints.empty()) prob = pagmo::problem{pagmo::unconstrain{prob, "death penalty"}};
  // NSGA-II with pagmo's defaults for crossover (0.95, eta 10) and mutation (1/n, eta 50).
  const pagmo::bfe batch{DesignBatchEvaluator{shared}};
  pagmo::population pop{prob, batch, static_cast<pagmo::population::size_type>(np), st.optimise.seed};
  const double mutation = 1.0 / static_cast<double>(st.parameters.size());
  pagmo::nsga2 nsga(static_cast<unsigned>(gens), 0.95, 10.0, mutation, 50.0, st.optimise.seed);
  nsga.set_bfe(batch);
  pagmo::algorithm algo{nsga};
  pop = algo.evolve(pop);

  OptimiseResult r;
  r.generations = gens;
  r.evaluated = shared->evaluated;
  r.points = shared->points;
  r.fitness_calls = shared->calls;
  r.unit_evaluations = shared->units;
  r.database = db.path();
  // The front's designs evaluated once more, as new design numbers after the optimiser's:
  // the report shows these rows, and says where a number came out otherwise (a planner's
  // wall-clock budget can end a search differently).
  const std::vector<size_t> front = pareto_set(st, r.evaluated);
  std::vector<std::pair<std::vector<std::string>, std::string>> again_designs;
  for (size_t i : front) again_designs.emplace_back(r.evaluated[i].levels, r.evaluated[i].values);
  const std::vector<DesignSummary> again_all = shared->evaluate_designs(again_designs, static_cast<int>(r.points.size()));
  for (size_t k = 0; k < front.size(); ++k) {
    const DesignSummary& found = r.evaluated[front[k]];
    const int id = static_cast<int>(r.points.size());
    const DesignSummary& again = again_all[k];
    r.points.push_back(found.levels);
    r.reevaluated.push_back(again);
    r.unit_evaluations += st.members.size();
    ParetoPoint p;
    for (const std::string& level : found.levels) p.x.push_back(std::stod(level));
    for (const std::string& n : st.optimise.objectives) {
      p.objectives.push_back(design_objective(st, found, n));
      p.reevaluated.push_back(design_objective(st, again, n));
    }
    p.feasible = true;
    p.found_as = found.design;
    p.design = id;
    r.front.push_back(p);
  }
  r.elapsed_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::string pareto_csv(const DesignStudy& st, const std::vector<ParetoPoint>& front) {
  std::ostringstream o;
  o.precision(10);
  for (const StudyParameter& p : st.parameters) o << p.name << ",";
  for (const std::string& n : st.optimise.objectives) o << n << ",";
  for (const std::string& n : st.optimise.objectives) o << n << " (re-evaluated),";
  o << "feasible,found_as_design,design\n";
  for (const ParetoPoint& p : front) {
    for (double x : p.x) o << x << ",";
    for (double y : p.objectives) o << y << ",";
    for (double y : p.reevaluated) o << y << ",";
    o << (p.feasible ? 1 : 0) << "," << p.found_as << "," << p.design << "\n";
  }
  return o.str();
}

nlohmann::json pareto_json(const DesignStudy& st, const OptimiseResult& r) {
  nlohmann::json j;
  j["study"] = st.name;
  j["algorithm"] = {{"name", "NSGA-II (pagmo)"},
                    {"generations", r.generations},
                    {"population", st.optimise.population},
                    {"seed", st.optimise.seed}};
  nlohmann::json params = nlohmann::json::array();
  for (const StudyParameter& p : st.parameters) params.push_back({{"name", p.name}, {"path", p.path}, {"from", p.from}, {"to", p.to}});
  j["parameters"] = params;
  nlohmann::json objectives = nlohmann::json::array();
  for (const std::string& n : st.optimise.objectives) objectives.push_back({{"name", n}, {"maximised", maximised(n)}});
  j["objectives"] = objectives;
  nlohmann::json cons = nlohmann::json::array();
  for (const auto& c : st.optimise.constraints)
    cons.push_back({{"objective", c.objective}, {"at_least", c.at_least}, {"bound", c.bound}});
  j["constraints"] = cons;
  j["designs_evaluated"] = r.evaluated.size();
  j["fitness_calls"] = r.fitness_calls;
  j["unit_evaluations"] = r.unit_evaluations;
  j["elapsed_s"] = r.elapsed_ms / 1000.0;
  nlohmann::json front = nlohmann::json::array();
  for (const ParetoPoint& p : r.front) {
    nlohmann::json e;
    const auto named = [](const auto& names, const std::vector<double>& values) {
      nlohmann::json o = nlohmann::json::object();
      for (size_t i = 0; i < names.size() && i < values.size(); ++i) o[names[i]] = values[i];
      return o;
    };
    std::vector<std::string> params;
    for (const StudyParameter& sp : st.parameters) params.push_back(sp.name);
    e["parameters"] = named(params, p.x);
    e["objectives"] = named(st.optimise.objectives, p.objectives);
    e["reevaluated"] = named(st.optimise.objectives, p.reevaluated);
    e["feasible"] = p.feasible;
    e["found_as_design"] = p.found_as;
    e["design"] = p.design;
    front.push_back(e);
  }
  j["front"] = front;
  return j;
}

}  // namespace manikin
