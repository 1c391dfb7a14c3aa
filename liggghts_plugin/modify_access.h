// Reaches Modify's private fix/compute factory maps (LIGGGHTS has no plugin loader).
//
// Standard C++ waives access checking for the template arguments of an explicit instantiation
// ([temp.explicit]/12), so instantiating a template with &Modify::fix_map is legal even though the
// member is private. The instantiated template defines a friend function that hands the member
// pointer out. Include this header from exactly one translation unit.
#pragma once

#include <map>
#include <string>

#include "modify.h"
#include "style_registry.h"

namespace liggghts_hybrid {
namespace detail {

template <class Tag, typename Tag::type Member>
struct PrivateMemberAccess {
  friend typename Tag::type member_pointer(Tag) { return Member; }
};

struct ModifyFixMap {
  using type = std::map<std::string, FixCreator> *LAMMPS_NS::Modify::*;
  friend type member_pointer(ModifyFixMap);
};
struct ModifyComputeMap {
  using type = std::map<std::string, ComputeCreator> *LAMMPS_NS::Modify::*;
  friend type member_pointer(ModifyComputeMap);
};

template struct PrivateMemberAccess<ModifyFixMap, &LAMMPS_NS::Modify::fix_map>;
template struct PrivateMemberAccess<ModifyComputeMap, &LAMMPS_NS::Modify::compute_map>;

inline std::map<std::string, FixCreator> &fix_factory(LAMMPS_NS::Modify &modify) {
  return *(modify.*member_pointer(ModifyFixMap{}));
}
inline std::map<std::string, ComputeCreator> &compute_factory(LAMMPS_NS::Modify &modify) {
  return *(modify.*member_pointer(ModifyComputeMap{}));
}

}  // namespace detail
}  // namespace liggghts_hybrid
