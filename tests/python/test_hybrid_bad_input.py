"""Every validated keyword of fix mpm/material and fix hybrid/coupling, given a bad value, stops the run
on all ranks with a LIGGGHTS error naming the fix id, the keyword and the value."""
import pytest

from conftest import DECKS, HYBRID, run

ZONES = (DECKS / "hybrid_column_hybrid.in").read_text()
DECK = (DECKS / "hybrid_column.in").read_text()

CASES = {
    # id: (text to replace in the zone file or deck, replacement, expected fragments)
    "unknown_keyword": ("pin band hybrid", "pin band hybrid bogus 1",
                        ["fix hyb hybrid/coupling", "unknown keyword 'bogus'"]),
    "negative_cell": ("cell 0.01", "cell -0.01", ["fix hyb hybrid/coupling", "keyword 'cell' value '-0.01'"]),
    "bad_kernel": ("ppc 2", "ppc 2 kernel cubic", ["fix hyb", "keyword 'kernel' value 'cubic' is not one of"]),
    "bad_ppc": ("ppc 2", "ppc 0", ["fix hyb", "keyword 'ppc' value '0' is outside"]),
    "bad_weight": ("ppc 2", "ppc 2 hybrid_weight 1.5", ["fix hyb", "keyword 'hybrid_weight' value '1.5'"]),
    "bad_transfer": ("ppc 2", "ppc 2 transfer mls", ["fix hyb", "keyword 'transfer' value 'mls'"]),
    "bad_advect": ("ppc 2", "ppc 2 transfer picflip advect nodes", ["fix hyb", "keyword 'advect' value 'nodes' is not one of"]),
    "flip_with_apic": ("ppc 2", "ppc 2 flip 0.5", ["fix hyb hybrid/coupling", "keyword 'flip' value '0.5'", "only with 'transfer picflip'"]),
    "advect_grid_with_apic": ("ppc 2", "ppc 2 advect grid",
                              ["fix hyb hybrid/coupling", "keyword 'advect' value 'grid'", "needs transfer picflip"]),
    "missing_material_fix": ("material sand", "material nosuch",
                             ["fix hyb", "keyword 'material' value 'nosuch' is not a fix id"]),
    "self_twin": ("twin 1 2", "twin 1 1", ["fix hyb", "keyword 'twin' value '1'", "its own twin"]),
    "twin_out_of_range": ("twin 1 2", "twin 1 9", ["fix hyb", "keyword 'twin' value '9' is outside"]),
    "point_type_missing": ("point_type 3", "", ["fix hyb", "keyword 'point_type' is required"]),
    "unknown_pin_region": ("pin band hybrid", "pin nowhere hybrid",
                           ["fix hyb", "keyword 'pin' value 'nowhere' is not a region id"]),
    "bad_pin_label": ("pin band hybrid", "pin band solid", ["fix hyb", "keyword 'pin' value 'solid' is not one of"]),
    "friction_out_of_range": ("friction 30", "friction 95",
                              ["fix sand mpm/material", "keyword 'friction' value '95' is outside"]),
    "poisson_out_of_range": ("poisson 0.3", "poisson 0.5", ["fix sand mpm/material", "keyword 'poisson' value '0.5'"]),
    "shear_friction_out_of_range": ("friction 30", "shear_friction 1.8",
                                    ["fix sand mpm/material", "keyword 'shear_friction' value '1.8' is outside"]),
    "friction_given_twice": ("friction 30", "friction 30 shear_friction 0.4",
                             ["fix sand mpm/material", "keyword 'shear_friction': the friction is given twice"]),
    "density_missing": ("density 1500 ", "", ["fix sand mpm/material", "keyword 'density' is required"]),
    "material_unknown_keyword": ("friction 30", "friction 30 stiffness 3",
                                 ["fix sand mpm/material", "unknown keyword 'stiffness'"]),
    # friction 30 deg shears at mu_s = 0.693 in plane shear
    "inertial_limit_below_static": ("friction 30", "friction 30 inertial 0.5 0.3 0.003 2500",
                                    ["fix sand mpm/material", "keyword 'inertial' value 0.5", "below the static friction 0.69"]),
    "inertial_i0_zero": ("friction 30", "friction 30 inertial 0.8 0 0.003 2500",
                         ["fix sand mpm/material", "keyword 'inertial' value '0' is outside"]),
    "inertial_missing_value": ("friction 30", "friction 30 inertial 0.8 0.3 0.003",
                               ["fix sand mpm/material", "keyword 'inertial' needs a value"]),
    "inertial_with_hardening": ("friction 30", "hardening 35 9 0.2 10 inertial 0.8 0.3 0.003 2500",
                                ["fix sand mpm/material", "keyword 'inertial' does not combine with 'hardening'"]),
    "inertial_with_picflip": ("friction 30\nfix     hyb all hybrid/coupling material sand cell 0.01 ppc 2",
                              "friction 30 inertial 0.8 0.3 0.003 2500\n"
                              "fix     hyb all hybrid/coupling material sand cell 0.01 ppc 2 transfer picflip",
                              ["fix hyb hybrid/coupling", "keyword 'transfer' value 'picflip'", "keyword 'inertial'"]),
    "every_one": ("pin band hybrid", "pin band hybrid every 1", ["fix hyb", "keyword 'every' value '1' is below 2"]),
    "every_without_distribution": ("pin band hybrid", "pin band hybrid every 100",
                                   ["fix hyb", "keyword 'every' value '100' needs keyword 'distribution'"]),
    "distribution_without_seed": ("pin band hybrid", "pin band hybrid every 100 distribution pdd",
                                  ["fix hyb", "keyword 'distribution' value 'pdd' needs keyword 'seed'"]),
    "seed_not_prime": ("pin band hybrid", "pin band hybrid seed 15485865",
                       ["fix hyb", "keyword 'seed' value '15485865' is not a prime"]),
    "distribution_not_a_fix": ("pin band hybrid", "pin band hybrid every 100 distribution nosuch seed 15485867",
                               ["fix hyb", "keyword 'distribution' value 'nosuch' is not a fix id"]),
    "distribution_of_other_style": ("pin band hybrid", "pin band hybrid every 100 distribution pts seed 15485867",
                                    ["fix hyb", "keyword 'distribution' value 'pts' is a fix of style",
                                     "not particledistribution/discrete"]),
    "bad_placement": ("pin band hybrid", "pin band hybrid placement lattice",
                      ["fix hyb", "keyword 'placement' value 'lattice' is not one of"]),
    "overlap_out_of_range": ("pin band hybrid", "pin band hybrid overlap 0.7",
                             ["fix hyb", "keyword 'overlap' value '0.7' is outside"]),
    # np 2 splits the 0.161 m high box along z: 0.08 m per rank holds 2 nodes of cells of 0.04 m, under the ghost
    # layer; only that rank sees it, and its error must stop the run (it used to hang the other rank)
    "cell_too_coarse_for_the_subdomains": ("cell 0.01", "cell 0.04",
                                           ["fix hyb", "keyword 'cell' value '0.04'", "fewer than the ghost layer"]),
    "train_negative": ("pin band hybrid", "pin band hybrid train_periods -2",
                       ["fix hyb", "keyword 'train_periods' value '-2' is outside"]),
    "train_tolerance_without_train": ("pin band hybrid", "pin band hybrid train_tolerance 0.8",
                                      ["fix hyb", "keyword 'train_tolerance' needs keyword 'train_periods'"]),
    "train_tolerance_out_of_range": ("pin band hybrid", "pin band hybrid every 100 distribution pdd seed 15485867 "
                                     "train_periods 3 train_tolerance 1.5",
                                     ["fix hyb", "keyword 'train_tolerance' value '1.5' is outside"]),
    "train_without_every": ("pin band hybrid", "pin band hybrid train_periods 3",
                            ["fix hyb", "keyword 'train_periods' value '3' needs keyword 'every'"]),
    "oracle_unknown": ("pin band hybrid", "pin band hybrid oracle fuzzy",
                       ["fix hyb", "keyword 'oracle' value 'fuzzy' is not one of"]),
    "oracle_keyword_without_oracle": ("pin band hybrid", "pin band hybrid depth 0.03",
                                      ["fix hyb", "keyword 'depth' needs 'oracle distance'"]),
    "length_not_a_length": ("cell 0.01", "cell 4x", ["fix hyb", "keyword 'cell' value '4x' is not a length"]),
    "diameter_zero": ("cell 0.01", "cell 4d diameter 0", ["fix hyb", "keyword 'diameter' value '0' is outside"]),
    "mpm_every_word": ("pin band hybrid", "pin band hybrid mpm_every fast",
                       ["fix hyb", "keyword 'mpm_every' value 'fast' is outside [1, 1000] (or 'auto')"]),
    "oracle_band_thicker_than_depth": ("pin band hybrid",
                                       "pin band hybrid oracle distance depth 0.02 half_thickness 0.03 window 0.006",
                                       ["fix hyb", "keyword 'half_thickness' value '0.03' is outside (0, depth)"]),
    "oracle_packing_out_of_range": ("pin band hybrid",
                                    "pin band hybrid oracle distance depth 0.03 half_thickness 0.01 window 0.006 "
                                    "packing 1.2", ["fix hyb", "keyword 'packing' value '1.2' is outside"]),
    "oracle_bad_walls": ("pin band hybrid", "pin band hybrid oracle distance depth 0.03 half_thickness 0.01 "
                         "window 0.006 walls sticky", ["fix hyb", "keyword 'walls' value 'sticky' is not one of"]),
    "oracle_shear_without_floor": ("pin band hybrid", "pin band hybrid oracle distance depth 0.03 half_thickness "
                                   "0.01 window 0.006 shear 0.1 shear_length 0.003",
                                   ["fix hyb", "needs keyword 'shear_floor'"]),
    "oracle_release_out_of_range": ("pin band hybrid", "pin band hybrid oracle distance depth 0.03 half_thickness "
                                    "0.01 window 0.006 shear 0.1 shear_floor 1 shear_length 0.003 shear_release 1.5",
                                    ["fix hyb", "keyword 'shear_release' value '1.5' is outside"]),
    "oracle_persist_zero": ("pin band hybrid", "pin band hybrid oracle distance depth 0.03 half_thickness "
                            "0.01 window 0.006 shear 0.1 shear_floor 1 shear_length 0.003 shear_persist 0",
                            ["fix hyb", "keyword 'shear_persist' value '0' is outside"]),
    "oracle_persist_without_shear": ("pin band hybrid", "pin band hybrid oracle distance depth 0.03 half_thickness "
                                     "0.01 window 0.006 shear_persist 3",
                                     ["fix hyb", "keyword 'shear_persist' needs keyword 'shear' above 0"]),
    "oracle_reach_zero": ("pin band hybrid", "pin band hybrid oracle distance depth 0.03 half_thickness "
                          "0.01 window 0.006 shear 0.1 shear_floor 1 shear_length 0.003 shear_reach 0",
                          ["fix hyb", "keyword 'shear_reach' value '0' is outside"]),
    "oracle_reach_without_shear": ("pin band hybrid", "pin band hybrid oracle distance depth 0.03 half_thickness "
                                   "0.01 window 0.006 shear_reach 0.006",
                                   ["fix hyb", "keyword 'shear_reach' needs keyword 'shear' above 0"]),
    "oracle_release_without_shear": ("pin band hybrid", "pin band hybrid oracle distance depth 0.03 half_thickness "
                                     "0.01 window 0.006 shear_release 0.5",
                                     ["fix hyb", "keyword 'shear_release' needs keyword 'shear' above 0"]),
    "oracle_refine_out_of_range": ("pin band hybrid", "pin band hybrid oracle distance depth 0.03 half_thickness "
                                   "0.01 window 0.006 refine 0", ["fix hyb", "keyword 'refine' value '0' is outside"]),
    "sticky_not_a_wall": ("pin band hybrid", "pin band hybrid sticky gravi",
                          ["fix hyb", "keyword 'sticky' value 'gravi' is not the id of a wall/gran fix"]),
    "sticky_unknown_fix": ("pin band hybrid", "pin band hybrid sticky nosuchwall",
                           ["fix hyb", "keyword 'sticky' value 'nosuchwall' is not the id of a wall/gran fix"]),
    "wall_friction_not_a_wall": ("pin band hybrid", "pin band hybrid wall_friction gravi 0.3",
                                 ["fix hyb", "keyword 'wall_friction' value 'gravi' is not the id of a wall/gran fix"]),
    "wall_friction_negative": ("pin band hybrid", "pin band hybrid wall_friction floor -0.2",
                               ["fix hyb", "keyword 'wall_friction' value '-0.2' is outside"]),
    "wall_friction_twice": ("pin band hybrid", "pin band hybrid wall_friction floor 0.2 wall_friction floor 0.3",
                            ["fix hyb", "keyword 'wall_friction' value 'floor' is given twice"]),
    "wall_friction_on_sticky_wall": ("pin band hybrid", "pin band hybrid sticky floor wall_friction floor 0.2",
                                     ["fix hyb", "keyword 'wall_friction' value 'floor'", "keyword 'sticky'"]),
    # the continuum reads gravity once per run: a gravity that varies during it is refused, not frozen
    "gravity_from_variables": ("pin band hybrid", "pin band hybrid\nunfix gravi\nvariable gz equal -9.81\n"
                               "fix gravi all gravity 1.0 vector 0.0 0.0 v_gz",
                               ["fix hyb", "fix gravi (gravity) is given by variables"]),
    "time_step_above_limit": ("youngs 5e6", "youngs 5e12",
                              ["fix hyb hybrid/coupling", "exceeds the continuum's stable limit",
                               "keyword 'cell' value '0.01'"]),
    "fix_modify_shear_without_oracle2": ("pin band hybrid", "pin band hybrid\nfix_modify hyb shear 1",
                                         ["fix_modify hyb", "keyword 'shear' value '1' needs oracle 2 set up"]),
    "fix_modify_shear_negative": ("pin band hybrid", "pin band hybrid oracle distance depth 0.03 half_thickness "
                                  "0.01 window 0.006 shear 0.1 shear_floor 1 shear_length 0.003\n"
                                  "fix_modify hyb shear -1",
                                  ["fix_modify hyb", "keyword 'shear' value '-1' is outside"]),
    "fix_modify_shear_without_value": ("pin band hybrid", "pin band hybrid\nfix_modify hyb shear",
                                       ["fix_modify hyb", "keyword 'shear' needs a value"]),
    "mpm_every_zero": ("pin band hybrid", "pin band hybrid mpm_every 0",
                       ["fix hyb", "keyword 'mpm_every' value '0' is outside"]),
    # 3 x 2e-5 s against the continuum's limit of 0.3 x 0.01 m / 67 m/s = 4.5e-5 s
    "mpm_every_above_limit": ("pin band hybrid", "pin band hybrid mpm_every 3",
                              ["fix hyb hybrid/coupling", "keyword 'mpm_every' value '3'",
                               "exceeds the continuum's stable limit", "keyword 'cell' value '0.01'"]),
}

DECK_CASES = {
    "stats_without_coupler": ("run             ${nhold}", "compute st all hybrid/stats\nrun             ${nhold}",
                              ["compute st hybrid/stats", "needs exactly one argument"]),
    "stats_of_other_fix": ("run             ${nhold}", "compute st all hybrid/stats gravi\nrun             ${nhold}",
                           ["compute st hybrid/stats", "value 'gravi' is a fix of style 'gravity'"]),
    "missing_exclusion": ("exclude type 3 5", "", ["fix hyb", "keyword 'point_type' value '3'",
                                                   "neigh_modify exclude type 3 5"]),
    "twin_modulus_not_halved": ("youngsModulus peratomtype 1e7 5e6", "youngsModulus peratomtype 1e7 1e7",
                                ["fix hyb", "keyword 'twin' value '1 2'", "youngsModulus of type 2"]),
    # every per-type and per-type-pair property is checked, not only those the contact model reads
    "twin_other_per_type_property": ("fix m2 all property/global", "fix m9 all property/global thermalConductivity "
                                     "peratomtype 1 2 1 1 1\nfix m2 all property/global",
                                     ["fix hyb", "keyword 'twin' value '1 2': thermalConductivity of type 2 is 2",
                                      "must equal that of type 1 = 1"]),
    "twin_other_pair_property": ("fix m2 all property/global", "fix m9 all property/global cohesionEnergyDensity "
                                 "peratomtypepair 5 0 0 0 0 0  0 7 0 0 0  0 0 0 0 0  0 0 0 0 0  0 0 0 0 0\n"
                                 "fix m2 all property/global",
                                 ["fix hyb", "keyword 'twin': cohesionEnergyDensity of types 2 2 differs from that "
                                  "of their base types 1 1"]),
    "twin_poisson_differs": ("poissonsRatio peratomtype 0.3 0.3", "poissonsRatio peratomtype 0.3 0.25",
                             ["fix hyb", "keyword 'twin' value '1 2': poissonsRatio of type 2 is 0.25"]),
    "integrator_on_all": ("fix integr grains nve/sphere", "fix integr all nve/sphere",
                          ["fix hyb", "fix integr (nve/sphere) integrates group all"]),
    # a translating mesh follows the continuum's walls; a rotating one is refused, not frozen in place
    "rotating_floor_mesh": ("meshes floormesh\n", "meshes floormesh\nfix spin all move/mesh mesh floormesh rotate "
                            "origin 0.0 0.0 0.0 axis 0.0 0.0 1.0 period 1.0\n",
                            ["fix hyb", "fix floormesh: a rotating or scaling mesh does not bound the continuum"]),
}


def run_case(workdir, deck, zones, np=2):
    (workdir / "hybrid_column_hybrid.in").write_text(zones)
    (workdir / "floor.stl").write_text((DECKS / "floor.stl").read_text())
    (workdir / "in.deck").write_text(deck)
    res = run(HYBRID, ["-in", "in.deck", "-var", "decks", str(workdir), "-var", "nsettle", "1", "-var", "nhold", "2000",
                       "-log", "none"], np, workdir, timeout=300)
    return res.returncode, res.stdout + res.stderr


@pytest.mark.parametrize("case", sorted(CASES))
def test_zone_file_keyword(workdir, case):
    old, new, expected = CASES[case]
    assert old in ZONES
    code, out = run_case(workdir, DECK, ZONES.replace(old, new, 1))
    assert code != 0
    assert "ERROR" in out
    for fragment in expected:
        assert fragment in out, (fragment, out[-2000:])


@pytest.mark.parametrize("case", sorted(DECK_CASES))
def test_deck_configuration(workdir, case):
    old, new, expected = DECK_CASES[case]
    assert old in DECK
    code, out = run_case(workdir, DECK.replace(old, new, 1), ZONES)
    assert code != 0
    for fragment in expected:
        assert fragment in out, (fragment, out[-2000:])


def test_shear_friction_sets_the_cone_from_a_plane_shear_coefficient(workdir):
    """The coefficient a DEM shear test gives becomes the cone's angle by sin(phi) = 3 mu / (2 sqrt(3) + mu)
    (mu 0.5: 22.2344 deg, the angle DruckerPrager.SteadyPlaneShearStressRatio shears at 0.5), and the deck runs."""
    assert "friction 30" in ZONES
    (workdir / "hybrid_column_hybrid.in").write_text(ZONES.replace("friction 30", "shear_friction 0.5", 1))
    (workdir / "floor.stl").write_text((DECKS / "floor.stl").read_text())
    (workdir / "in.deck").write_text(DECK)
    res = run(HYBRID, ["-in", "in.deck", "-var", "decks", str(workdir), "-var", "nsettle", "1", "-var", "nhold", "2000",
                       "-log", "none"], 2, workdir, timeout=300)
    out = res.stdout + res.stderr
    assert res.returncode == 0, out[-2000:]
    assert out.count("fix sand mpm/material: shear_friction 0.5 is a friction angle of 22.2344 deg") == 1, out[-2000:]


# Lengths in grain diameters and the derived defaults: the deck's grains all have d = 0.004 m, the material
# E 5e6 Pa, nu 0.3, 1500 kg/m^3 (wave speed sqrt(M / rho)), the timestep 2e-5 s, cfl 0.3.
DERIVED = {
    "cell_default": ("cell 0.01 ", "", ["cell 0.016 = 4d (default), d = 0.004 (the mean of"]),
    "cell_in_diameters": ("cell 0.01 ", "cell 2.5d ", ["cell 0.01 = 2.5d, d = 0.004 (the mean of"]),
    "oracle_defaults": ("pin band hybrid", "pin band hybrid oracle distance distribution pdd seed 15485867",
                        ["half_thickness 0.004 = 1d (default), d = 0.004 (the number mean of distribution pdd)",
                         "window 0.024 = 6d (default)",
                         # the farthest level-set node of the first whole cell: 1 + 3/4 cell (0.01) from a surface
                         "depth 0.0215 = half_thickness + 1.75 cell (default",
                         "walls discrete (default: grains along every wall"]),
    "oracle_depth_refine_1": ("pin band hybrid", "pin band hybrid oracle distance refine 1 distribution pdd "
                              "seed 15485867", ["depth 0.019 = half_thickness + 1.5 cell (default"]),
    "oracle_depth_given": ("pin band hybrid", "pin band hybrid oracle distance depth 3d distribution pdd "
                           "seed 15485867", ["depth 0.012 = 3d, d = 0.004"]),
}


@pytest.mark.parametrize("case", sorted(DERIVED))
def test_lengths_in_grain_diameters(workdir, case):
    old, new, expected = DERIVED[case]
    assert old in ZONES
    code, out = run_case(workdir, DECK, ZONES.replace(old, new, 1))
    assert code == 0, out[-2000:]
    for fragment in expected:
        assert out.count("fix hyb hybrid/coupling: " + fragment) == 1, (fragment, out[-2000:])


def test_mpm_every_auto_is_the_largest_stable_multiple(workdir):
    young, nu, rho, cell, dt, cfl = 5e6, 0.3, 1500.0, 0.01, 2e-5, 0.3
    wave = (young * (1 - nu) / ((1 + nu) * (1 - 2 * nu)) / rho) ** 0.5
    k = max(1, int(cfl * cell / (1.1 * wave) / dt))
    assert k == 2  # the case must sub-cycle, or it tests nothing
    code, out = run_case(workdir, DECK, ZONES.replace("mpm_every ${mpmevery}", "", 1))
    assert code == 0, out[-2000:]
    assert f"fix hyb hybrid/coupling: mpm_every {k} (auto:" in out, out[-2000:]


def test_cell_in_diameters_is_fitted_to_a_periodic_axis(workdir):
    """x periodic over 0.042 m: the default cell 4d = 0.016 becomes 0.042 / 3 = 0.014, said so."""
    deck = DECK.replace("boundary        f f f", "boundary        p f f", 1)
    assert deck != DECK
    code, out = run_case(workdir, deck, ZONES.replace("cell 0.01 ", "", 1))
    assert code == 0, out[-2000:]
    assert out.count("fix hyb hybrid/coupling: cell 0.014 (0.016 rounded so that the periodic axis 0, length "
                     "0.042, holds 3 cells)") == 1, out[-2000:]
