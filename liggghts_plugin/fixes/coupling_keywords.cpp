#include "fixes/coupling_keywords.h"

#include <functional>
#include <map>
#include <sstream>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "lammps.h"

#include "deck_args.h"
#include "host/deck_checks.h"
#include "mpm/errors.h"

namespace liggghts_hybrid {

std::string keyword_message(const std::exception &e) { return std::string("keyword ") + e.what(); }

namespace {

bool is_prime(int n) {
  for (int q = 2; static_cast<long>(q) * q <= n; ++q)
    if (n % q == 0) return false;
  return n > 1;
}

// Reads one keyword after another into a CouplingKeywords, then checks how they combine.
class Parser {
 public:
  Parser(LAMMPS_NS::LAMMPS *lmp, const std::string &who, int narg, char **arg)
      : lmp_(lmp), a_(lmp, who, narg, arg, 3), ntypes_(lmp->atom->ntypes) {
    k_.types.twin_of.assign(ntypes_ + 1, 0);
    k_.types.base_of.assign(ntypes_ + 1, 0);
  }

  CouplingKeywords parse() {
    const auto table = handlers();
    while (!a_.done()) {
      const std::string kw = a_.keyword();
      auto h = table.find(kw);
      if (h == table.end()) a_.unknown(kw);
      given_.push_back(kw);
      h->second(kw);
    }
    derive_lengths();
    fit_cell_to_periodic_axes();
    if (k_.oracle_on && !given("depth")) derive_depth();
    if (k_.oracle_on && !given("walls")) {
      k_.oracle.walls_discrete = true;
      report("walls discrete (default: grains along every wall, so that an opening in a wall and a flow along it "
             "stay grains)");
    }
    check_required();
    check_oracle();
    check_conversions();
    return k_;
  }

 private:
  using Handler = std::function<void(const std::string &)>;
  std::map<std::string, Handler> handlers();
  void add_continuum_keywords(std::map<std::string, Handler> &t);
  void add_zone_keywords(std::map<std::string, Handler> &t);
  void add_conversion_keywords(std::map<std::string, Handler> &t);
  void twin(const std::string &kw);
  void length(const std::string &kw, double *target);
  void derive_lengths();
  void derive_depth();
  void fit_cell_to_periodic_axes();
  void report(const std::string &line) const;
  void check_required();
  void check_oracle();
  void check_conversions();
  bool given(const std::string &kw) const {
    for (const std::string &g : given_)
      if (g == kw) return true;
    return false;
  }
  template <class F>
  void module_check(F &&validate, const std::string &prefix = "") {
    try {
      validate();
    } catch (const mpm::ParameterError &e) {
      a_.fail(prefix + keyword_message(e));
    }
  }

  LAMMPS_NS::LAMMPS *lmp_;
  DeckArgs a_;
  const int ntypes_;
  CouplingKeywords k_;
  std::vector<std::string> given_;
  // lengths in grain diameters, given ("4d") or by default, resolved once the keywords are read
  struct InDiameters {
    std::string keyword;
    double multiple;
    double *target;
    bool by_default;
  };
  std::vector<InDiameters> in_diameters_;
  double diameter_ = 0.0;  // keyword 'diameter'
};

std::map<std::string, Parser::Handler> Parser::handlers() {
  std::map<std::string, Handler> t;
  t["material"] = [this](const std::string &kw) { k_.material_id = a_.word(kw); };
  t["point_type"] = [this](const std::string &kw) { k_.types.point_type = a_.integer(kw, 1, ntypes_); };
  t["twin"] = [this](const std::string &kw) { twin(kw); };
  t["hybrid_weight"] = [this](const std::string &kw) { k_.hybrid_weight = a_.real(kw, 0, 1, true, true); };
  add_continuum_keywords(t);
  add_zone_keywords(t);
  add_conversion_keywords(t);
  return t;
}

void Parser::add_continuum_keywords(std::map<std::string, Handler> &t) {
  mpm::SolverParams &s = k_.solver;
  t["cell"] = [this, &s](const std::string &kw) { length(kw, &s.h); };
  t["diameter"] = [this](const std::string &kw) { diameter_ = a_.real(kw, 0, 1e30, true); };
  t["ppc"] = [this](const std::string &kw) { k_.ppc = a_.integer(kw, 1, 8); };
  t["kernel"] = [this, &s](const std::string &kw) {
    s.kernel = a_.choice(kw, "quadratic|linear") == 0 ? mpm::KernelType::QuadraticBSpline : mpm::KernelType::Linear;
  };
  t["transfer"] = [this, &s](const std::string &kw) {
    s.transfer = a_.choice(kw, "apic|picflip") == 0 ? mpm::TransferScheme::APIC : mpm::TransferScheme::PicFlip;
  };
  t["flip"] = [this, &s](const std::string &kw) { s.flip_fraction = a_.real(kw, 0, 1); };
  t["advect"] = [this, &s](const std::string &kw) { s.advect_with_grid_velocity = a_.choice(kw, "points|grid") == 1; };
  t["origin"] = [this, &s](const std::string &kw) {
    for (int d = 0; d < 3; ++d) s.origin[d] = a_.real(kw, -1e30, 1e30);
    k_.origin_given = true;
  };
  t["cfl"] = [this, &s](const std::string &kw) { s.cfl = a_.real(kw, 0, 1, true); };
  t["local_damping"] = [this, &s](const std::string &kw) { s.local_damping = a_.real(kw, 0, 1, false, true); };
  t["mpm_every"] = [this](const std::string &kw) {
    const std::string v = a_.word(kw);
    if (v == "auto") {
      k_.mpm_every = 0;
      return;
    }
    char *end = nullptr;
    const long n = std::strtol(v.c_str(), &end, 10);
    if (end == v.c_str() || *end != '\0' || n < 1 || n > 1000)
      a_.fail("keyword 'mpm_every' value '" + v + "' is outside [1, 1000] (or 'auto')");
    k_.mpm_every = static_cast<int>(n);
  };
  t["sticky"] = [this](const std::string &kw) { k_.sticky_walls.push_back(a_.word(kw)); };
  t["wall_friction"] = [this](const std::string &kw) {
    const std::string wid = a_.word(kw);
    const double mu = a_.real(kw, 0, 1e30);
    for (const auto &w : k_.wall_friction)
      if (w.first == wid) a_.fail("keyword 'wall_friction' value '" + wid + "' is given twice");
    k_.wall_friction.emplace_back(wid, mu);
  };
}

void Parser::add_zone_keywords(std::map<std::string, Handler> &t) {
  mpm::OracleParams &o = k_.oracle;
  t["pin"] = [this](const std::string &kw) {
    PinKeyword p;
    p.region_id = a_.word(kw);
    if (lmp_->domain->find_region(const_cast<char *>(p.region_id.c_str())) < 0)
      a_.fail("keyword 'pin' value '" + p.region_id + "' is not a region id");
    p.label = static_cast<mpm::Zone>(a_.choice(kw, "discrete|hybrid|continuum"));
    k_.pins.push_back(p);
  };
  t["oracle"] = [this](const std::string &kw) { k_.oracle_on = a_.choice(kw, "none|distance") == 1; };
  t["packing"] = [this, &o](const std::string &kw) { o.phi_threshold = a_.real(kw, 0, 1, true, true); };
  t["refine"] = [this, &o](const std::string &kw) { o.refine = a_.integer(kw, 1, 8); };
  t["walls"] = [this, &o](const std::string &kw) { o.walls_discrete = a_.choice(kw, "continuum|discrete") == 1; };
  t["shear_release"] = [this, &o](const std::string &kw) { o.shear_release = a_.real(kw, 0, 1, true); };
  t["shear_persist"] = [this, &o](const std::string &kw) { o.shear_persist = a_.integer(kw, 1, 1000000); };
  t["shear"] = [this, &o](const std::string &kw) { o.shear_threshold = a_.real(kw, 0, 1e30, true); };
  t["shear_floor"] = [this, &o](const std::string &kw) { o.rate_floor = a_.real(kw, 0, 1e30, true); };
  const std::pair<const char *, double *> lengths[] = {{"depth", &o.depth},
                                                       {"half_thickness", &o.half_thickness},
                                                       {"window", &o.window},
                                                       {"shear_length", &o.grain_length},
                                                       {"shear_reach", &o.shear_reach}};
  for (const auto &p : lengths) {
    double *target = p.second;
    t[p.first] = [this, target](const std::string &kw) { length(kw, target); };
  }
}

void Parser::add_conversion_keywords(std::map<std::string, Handler> &t) {
  t["convert_at_start"] = [this](const std::string &kw) { k_.convert_at_start = a_.yes_no(kw); };
  t["every"] = [this](const std::string &kw) {
    k_.every = a_.integer(kw, 0, 1000000000);
    // the contact stress is tallied on the step before a conversion, scheduled at the one before that
    if (k_.every == 1) a_.fail("keyword 'every' value '1' is below 2 (0 = convert only at the start)");
  };
  t["distribution"] = [this](const std::string &kw) { k_.distribution_id = a_.word(kw); };
  t["overlap"] = [this](const std::string &kw) { k_.overlap = a_.real(kw, 0, 0.5); };
  t["attempts"] = [this](const std::string &kw) { k_.attempts = a_.integer(kw, 1, 100000); };
  t["placement"] = [this](const std::string &kw) { k_.relaxed_placement = a_.choice(kw, "relax|darts") == 0; };
  t["seed"] = [this](const std::string &kw) {
    k_.seed = a_.integer(kw, 10001, 2147483646);
    if (!is_prime(k_.seed)) a_.fail("keyword 'seed' value '" + std::to_string(k_.seed) + "' is not a prime (> 10000)");
  };
  t["train_periods"] = [this](const std::string &kw) { k_.training.max_periods = a_.integer(kw, 0, 1000000); };
  t["train_tolerance"] = [this](const std::string &kw) { k_.training.tolerance = a_.real(kw, 0, 1, true, false); };
}

void Parser::twin(const std::string &kw) {
  std::vector<int> &twin_of = k_.types.twin_of, &base_of = k_.types.base_of;
  const int base = a_.integer(kw, 1, ntypes_), tw = a_.integer(kw, 1, ntypes_);
  if (base == tw) a_.fail("keyword 'twin' value '" + std::to_string(tw) + "': a type cannot be its own twin");
  if (twin_of[base] || base_of[base] || twin_of[tw] || base_of[tw])
    a_.fail("keyword 'twin' value '" + std::to_string(base) + " " + std::to_string(tw) +
            "': each type may appear in one twin pair only");
  twin_of[base] = tw;
  base_of[tw] = base;
}

void Parser::length(const std::string &kw, double *target) {
  bool in_diameters = false;
  const double v = a_.length(kw, in_diameters);
  *target = v;
  if (in_diameters) in_diameters_.push_back({kw, v, target, false});
}

void Parser::report(const std::string &line) const {
  if (lmp_->comm->me != 0) return;
  const std::string text = a_.who() + ": " + line + "\n";
  if (lmp_->screen) std::fputs(text.c_str(), lmp_->screen);
  if (lmp_->logfile) std::fputs(text.c_str(), lmp_->logfile);
}

// The lengths the validated set-ups use, in mean grain diameters d (doc/fix_hybrid_coupling.md, Default),
// for those not given; then every length in d is resolved and printed with where d came from.
void Parser::derive_lengths() {
  mpm::OracleParams &o = k_.oracle;
  auto by_default = [this](const char *kw, double multiple, double *target) {
    if (!given(kw)) in_diameters_.push_back({kw, multiple, target, true});
  };
  by_default("cell", 4.0, &k_.solver.h);
  if (k_.oracle_on) {
    by_default("half_thickness", 1.0, &o.half_thickness);
    by_default("window", 6.0, &o.window);
    if (o.shear_threshold > 0.0) by_default("shear_length", 1.0, &o.grain_length);
  }
  if (in_diameters_.empty()) return;
  std::string source = "keyword 'diameter'";
  double d = diameter_;
  if (d == 0.0) d = mean_grain_diameter(lmp_, a_.who(), k_.distribution_id, k_.types, source);
  for (const InDiameters &l : in_diameters_) {
    std::ostringstream m;
    m << l.multiple << "d";
    if (!(d > 0.0))
      a_.fail("keyword '" + l.keyword + "' value '" + m.str() + (l.by_default ? "' (its default)" : "'") +
              " needs the mean grain diameter d, which is unknown here (" + source +
              "): give keyword 'diameter', or keyword 'distribution', or define the fix once the grains exist");
    *l.target = l.multiple * d;
    std::ostringstream line;
    line << l.keyword << " " << *l.target << " = " << m.str() << (l.by_default ? " (default)" : "") << ", d = " << d
         << " (" << source << ")";
    report(line.str());
  }
}

// A periodic axis must hold a whole number of cells. A cell in grain diameters (given as "4d" or by
// default) is a rule of thumb, not a measure, so it is rounded to the nearest length that fits; a cell
// given as a length is the user's, and the grid refuses it if it does not fit.
void Parser::fit_cell_to_periodic_axes() {
  bool in_d = false;
  for (const InDiameters &l : in_diameters_) in_d |= l.keyword == "cell";
  const LAMMPS_NS::Domain *domain = lmp_->domain;
  double &h = k_.solver.h;
  const double asked = h;
  int first = -1;
  for (int d = 0; d < 3 && in_d; ++d) {
    if (!domain->periodicity[d]) continue;
    const double length = domain->prd[d];
    if (first < 0) {
      first = d;
      h = length / std::max(1L, std::lround(length / h));
      continue;
    }
    const double n = length / h;
    if (std::abs(n - std::lround(n)) > 1e-6 * n) {
      std::ostringstream m;
      m << "keyword 'cell' value " << asked << " (in grain diameters): the periodic axes " << first << " and " << d
        << " (lengths " << domain->prd[first] << ", " << length << ") hold no common cell near it; give 'cell' as a "
        << "length that divides both";
      a_.fail(m.str());
    }
  }
  if (first < 0 || std::abs(h - asked) <= 1e-9 * asked) return;
  std::ostringstream line;
  line << "cell " << h << " (" << asked << " rounded so that the periodic axis " << first << ", length "
       << domain->prd[first] << ", holds " << std::lround(domain->prd[first] / h) << " cells)";
  report(line.str());
}

// The depth that keeps a whole discrete cell layer under every surface and wall (over an outlet too):
// 8d at the default cell of 4d and refine 2 (mpm::depth_for_a_discrete_layer says why).
void Parser::derive_depth() {
  mpm::OracleParams &o = k_.oracle;
  o.depth = mpm::depth_for_a_discrete_layer(k_.solver.h, o.refine, o.half_thickness);
  std::ostringstream line;
  line << "depth " << o.depth << " = half_thickness + " << (o.depth - o.half_thickness) / k_.solver.h
       << " cell (default: a whole discrete cell layer under every surface, at any grid alignment)";
  report(line.str());
}

void Parser::check_required() {
  const CouplingTypes &ty = k_.types;
  if (k_.material_id.empty()) a_.fail("keyword 'material' is required (the id of a fix mpm/material)");
  if (ty.point_type == 0) a_.fail("keyword 'point_type' is required (the atom type reserved for material points)");
  if (ty.is_base(ty.point_type) || ty.is_twin(ty.point_type))
    a_.fail("keyword 'point_type' value '" + std::to_string(ty.point_type) + "' is also in a twin pair");
  bool any_twin = false;
  for (int t = 1; t <= ntypes_; ++t) any_twin |= ty.is_base(t);
  if (!any_twin) a_.fail("keyword 'twin' is required: at least one 'twin BASE TWIN' pair of DEM types");
  if (!k_.origin_given)
    for (int d = 0; d < 3; ++d) k_.solver.origin[d] = lmp_->domain->boxlo[d];
  if (given("flip") && k_.solver.transfer != mpm::TransferScheme::PicFlip) {
    std::ostringstream value;
    value << k_.solver.flip_fraction;
    a_.fail("keyword 'flip' value '" + value.str() + "': only with 'transfer picflip' (apic has no FLIP fraction)");
  }
  module_check([this] { k_.solver.validate(); });
}

void Parser::check_oracle() {
  static const char *const oracle_only[] = {"packing", "refine", "walls", "depth", "half_thickness", "window",
                                            "shear", "shear_floor", "shear_length", "shear_release",
                                            "shear_persist", "shear_reach"};
  static const char *const shear_only[] = {"shear_release", "shear_persist", "shear_reach"};
  mpm::OracleParams &o = k_.oracle;
  if (!k_.oracle_on) {
    for (const std::string &g : given_)
      for (const char *kw : oracle_only)
        if (g == kw) a_.fail("keyword '" + g + "' needs 'oracle distance'");
    return;
  }
  auto need = [&](double v, const char *kw, const char *what) {
    if (v == 0.0) a_.fail(std::string("'oracle distance' needs keyword '") + kw + "' (" + what + ")");
  };
  need(o.depth, "depth", "coupling depth L below the dilute surface, length units");
  need(o.half_thickness, "half_thickness", "half thickness of the hybrid band, length units");
  need(o.window, "window", "side of the packing-fraction window, about 2 grain diameters");
  if (o.shear_threshold == 0.0)
    for (const std::string &g : given_)
      for (const char *kw : shear_only)
        if (g == kw) a_.fail("keyword '" + g + "' needs keyword 'shear' above 0 (oracle 2 is off)");
  if (o.shear_threshold > 0.0) {
    need(o.rate_floor, "shear_floor", "smallest strain rate that counts, 1/time units");
    need(o.grain_length, "shear_length", "grain diameter of the localization number");
  }
  o.h = k_.solver.h;
  for (int d = 0; d < 3; ++d) o.origin[d] = k_.solver.origin[d];
  module_check([&o] { o.validate(); }, "oracle: ");
}

void Parser::check_conversions() {
  const mpm::StressTrainingParams &tr = k_.training;
  module_check([&tr] { tr.validate(); });
  if (given("train_tolerance") && tr.max_periods == 0)
    a_.fail("keyword 'train_tolerance' needs keyword 'train_periods' above 0 (stress training is off)");
  if (tr.max_periods > 0 && k_.every == 0)
    a_.fail("keyword 'train_periods' value '" + std::to_string(tr.max_periods) +
            "' needs keyword 'every' (cells are held for whole conversion periods)");
  if (k_.every > 0 && k_.distribution_id.empty())
    a_.fail("keyword 'every' value '" + std::to_string(k_.every) +
            "' needs keyword 'distribution' (the grains that points in discrete cells become)");
  if (!k_.distribution_id.empty() && k_.seed == 0)
    a_.fail("keyword 'distribution' value '" + k_.distribution_id + "' needs keyword 'seed' (a prime > 10000)");
}

}  // namespace

CouplingKeywords parse_coupling_keywords(LAMMPS_NS::LAMMPS *lmp, const std::string &who, int narg, char **arg) {
  return Parser(lmp, who, narg, arg).parse();
}

}  // namespace liggghts_hybrid
