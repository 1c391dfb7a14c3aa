#include "style_registry.h"

#include <mpi.h>

#include <cstdio>
#include <stdexcept>

#include "comm.h"
#include "error.h"
#include "lammps.h"
#include "liggghts_hybrid_version.h"
#include "modify_access.h"

namespace liggghts_hybrid {

void StyleTable::check_new_name(const std::string &kind, const std::string &name) const {
  for (const auto &f : fixes_)
    if (kind == "fix" && f.name == name) throw std::logic_error("duplicate fix style " + name);
  for (const auto &c : computes_)
    if (kind == "compute" && c.name == name) throw std::logic_error("duplicate compute style " + name);
}

void StyleTable::add_fix(const std::string &name, FixCreator create) {
  check_new_name("fix", name);
  fixes_.push_back({name, create});
}

void StyleTable::add_compute(const std::string &name, ComputeCreator create) {
  check_new_name("compute", name);
  computes_.push_back({name, create});
}

std::string StyleTable::summary() const {
  std::string s;
  auto append = [&s](const std::string &kind, const std::string &name) {
    if (!s.empty()) s += ", ";
    s += kind + " " + name;
  };
  for (const auto &f : fixes_) append("fix", f.name);
  for (const auto &c : computes_) append("compute", c.name);
  return s.empty() ? "none" : s;
}

int StyleTable::install(LAMMPS_NS::LAMMPS *lmp) const {
  auto &fix_map = detail::fix_factory(*lmp->modify);
  auto &compute_map = detail::compute_factory(*lmp->modify);
  for (const auto &f : fixes_) {
    if (fix_map.count(f.name)) {
      const std::string msg = "liggghts-hybrid: fix style " + f.name + " already exists in LIGGGHTS";
      lmp->error->all(FLERR, msg.c_str());
    }
    fix_map[f.name] = f.create;
  }
  for (const auto &c : computes_) {
    if (compute_map.count(c.name)) {
      const std::string msg = "liggghts-hybrid: compute style " + c.name + " already exists in LIGGGHTS";
      lmp->error->all(FLERR, msg.c_str());
    }
    compute_map[c.name] = c.create;
  }

  if (lmp->comm->me == 0) {
    const std::string banner = std::string("liggghts-hybrid ") + version() + ", styles: " + summary() + "\n";
    if (lmp->screen) std::fputs(banner.c_str(), lmp->screen);
    if (lmp->logfile) std::fputs(banner.c_str(), lmp->logfile);
  }
  return static_cast<int>(fixes_.size() + computes_.size());
}

const char *version() { return LIGGGHTS_HYBRID_VERSION; }

}  // namespace liggghts_hybrid
