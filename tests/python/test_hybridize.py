"""tools/hybridize: lexing, the grown property tables, refusals, bad input, and decks that run."""
from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

from conftest import DECKS, HYBRID, SOURCE, STOCK, run
from liggghts_hybrid.logs import thermo_table
from liggghts_hybrid.deck_lexer import lex_file, lex_text

TOOL = str(SOURCE / "tools" / "hybridize")

# Two grain-ish types with every entry distinct, so that a wrong row or column shows.
SMALL_DECK = """\
variable E    index 2e7        # -var E changes the grains' modulus
variable fr   index 0.1
atom_style      granular
atom_modify     map array
boundary        f f f
newton          off
communicate     single vel yes
units           si
region          domain block -0.02 0.02 -0.02 0.02 0.0 0.06 units box
create_box      2 domain
neighbor        0.001 bin
neigh_modify    delay 0
fix m1 all property/global youngsModulus peratomtype ${E} 3e7
fix m2 all property/global poissonsRatio peratomtype 0.3 0.25
fix m3 all property/global coefficientRestitution peratomtypepair 2 0.5 0.6 0.6 0.7
fix m4 all property/global coefficientFriction peratomtypepair 2 &
    0.5 0.4 &
    0.4 0.3   # grain-wall friction 0.4
fix m5 all property/global coefficientRollingFriction peratomtypepair 2 ${fr} 0.2 0.2 0.3
fix m6 all property/global cohesionEnergyDensity peratomtypepair 2 100 200 200 300
fix m7 all property/global characteristicVelocity scalar 2.0
pair_style      gran model hertz tangential history rolling_friction cdt
pair_coeff      * *
timestep        2e-5
fix gravi all gravity 9.81 vector 0.0 0.0 -1.0
fix floor all wall/gran model hertz tangential history rolling_friction cdt primitive type 2 zplane 0.0
fix pts all particletemplate/sphere 15485863 atom_type 1 density constant 2500 radius constant 0.0015
fix pdd all particledistribution/discrete 32452867 1 pts 1.0
region          fill block -0.018 0.018 -0.018 0.018 0.01 0.055 units box
fix ins all insert/pack seed 32452843 distributiontemplate pdd insert_every once overlapcheck yes &
    all_in yes particles_in_region 200 region fill
fix integr all nve/sphere
run             100
run             100
"""


def hybridize(args: list[str], cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([TOOL] + args, cwd=cwd, capture_output=True, text=True, timeout=60)


def convert(tmp: Path, text: str, *extra: str) -> subprocess.CompletedProcess:
    (tmp / "plain.in").write_text(text)
    return hybridize(["plain.in", "-o", "hybrid.in", *extra], tmp)


def properties(path: Path) -> dict[str, tuple[str, list[str]]]:
    """name -> (kind, value words) of every property/global of a deck, read back with the lexer."""
    out = {}
    for c in lex_file(path):
        if c.name == "fix" and c.arg(3) == "property/global":
            out[c.arg(4)] = (c.arg(5), [w.value for w in c.words[6:]])
    return out


# ---------------------------------------------------------------- lexer
DECK_FILES = sorted(DECKS.glob("*.in")) + sorted((SOURCE / "input_scripts").glob("*/*.in"))


@pytest.mark.parametrize("path", DECK_FILES, ids=lambda p: p.name)
def test_lexer_round_trip(path):
    commands = lex_file(path)
    assert "".join(c.physical for c in commands) == path.read_text()


def test_lexer_words_continuations_comments_quotes():
    cmds = lex_text('fix a all print 10 "x # y" &\n   title none # done\nif "${a} > 1" then "run 5"\n', Path("t"))
    assert [w.value for w in cmds[0].words] == ["fix", "a", "all", "print", "10", "x # y", "title", "none"]
    assert cmds[0].logical[cmds[0].code_end:] == "# done"
    assert [[w.value for w in b.words] for b in cmds[1].branches] == [["run", "5"]]


# ---------------------------------------------------------------- the property tables
def expected_base(t: int, n: int) -> int:
    return t if t <= n else (t - n if t <= 2 * n else 1)


def test_tables_grow_to_twins_and_point_type(tmp_path):
    res = convert(tmp_path, SMALL_DECK)
    assert res.returncode == 0, res.stderr
    plain, hybrid = properties(tmp_path / "plain.in"), properties(tmp_path / "hybrid.in")
    n, size = 2, 5
    for name, (kind, values) in plain.items():
        new_kind, new = hybrid[name]
        assert new_kind == kind
        if kind == "scalar":
            assert new == values
        elif kind == "peratomtype":
            assert len(new) == size
            for t in range(1, size + 1):
                if name == "youngsModulus" and n < t <= 2 * n:
                    continue
                assert new[t - 1] == values[expected_base(t, n) - 1], (name, t)
        else:
            assert int(new[0]) == size and len(new) == 1 + size * size
            for i in range(1, size + 1):
                for j in range(1, size + 1):
                    got = new[1 + (i - 1) * size + j - 1]
                    want = values[1 + (expected_base(i, n) - 1) * n + expected_base(j, n) - 1]
                    assert got == want, (name, i, j)
    youngs = hybrid["youngsModulus"][1]
    assert float(youngs[3]) == pytest.approx(0.5 * 3e7, rel=1e-15)
    # a modulus given by a variable stays one: the twin's is 0.5 x the variable, defined before the table
    text = (tmp_path / "hybrid.in").read_text()
    var = youngs[2].strip("${}")
    assert f"variable {var} equal 0.5*(${{E}})" in text
    assert text.index(f"variable {var}") < text.index("youngsModulus")


def test_untouched_lines_are_kept_and_types_excluded(tmp_path):
    res = convert(tmp_path, SMALL_DECK)
    assert res.returncode == 0, res.stderr
    out = (tmp_path / "hybrid.in").read_text().splitlines()
    for line in SMALL_DECK.splitlines():
        if not line.startswith(("fix m", "    0.", "create_box", "fix floor", "fix ins", "fix integr")):
            assert line in out
    assert "create_box      5 domain" in out
    excl = [ln for ln in out if ln.startswith("neigh_modify") and "exclude" in ln][0].split()
    assert [excl[k:k + 4] for k in range(1, len(excl), 4)] == [["exclude", "type", "5", str(t)] for t in range(1, 6)]
    assert "fix integr hybridize_grains nve/sphere" in out
    coupling = [ln for ln in out if "hybrid/coupling" in ln][0]
    assert "point_type 5 twin 1 3" in coupling
    # before the last run: after the first `run 100`
    assert out.index(coupling) > out.index("run             100")
    assert "uncalibrated" in res.stderr


def test_at_run_and_pin(tmp_path):
    deck = SMALL_DECK.replace("fix integr all nve/sphere", "fix integr all nve/sphere\nregion bot block "
                              "INF INF INF INF INF 0.01 units box")
    res = convert(tmp_path, deck, "--at-run", "1", "--pin", "bot=discrete")
    assert res.returncode == 0, res.stderr
    out = (tmp_path / "hybrid.in").read_text().splitlines()
    coupling = [k for k, ln in enumerate(out) if "hybrid/coupling" in ln][0]
    assert coupling < out.index("run             100")
    assert "pin bot discrete" in out[coupling + 1]


def test_include_is_followed_and_rewritten(tmp_path):
    sub = tmp_path / "sub"
    sub.mkdir()
    head, tail = SMALL_DECK.split("pair_style", 1)
    (sub / "materials.in").write_text(head.split("neigh_modify    delay 0\n")[1])
    main = head.split("fix m1")[0] + "include ${dir}/materials.in\npair_style" + tail
    main = main.replace("variable fr ", "variable dir index sub\nvariable fr ")
    # the file is found through the index variable's default, but it needs changes and its name depends
    # on a variable: one rewritten copy could not serve every -var dir, so this is refused
    res = convert(tmp_path, main)
    assert res.returncode == 2 and "include ${dir}/materials.in" in res.stderr, res.stderr
    copy = tmp_path / "hybrid.materials.in"
    res = convert(tmp_path, main.replace("${dir}", "sub"))
    assert res.returncode == 0, res.stderr
    assert f"include {copy.resolve()}" in (tmp_path / "hybrid.in").read_text()
    assert properties(copy)["coefficientFriction"][1][0] == "5"


# ---------------------------------------------------------------- refusals (status 2) and bad input
MULTISPHERE = SMALL_DECK.replace(
    "fix pts all particletemplate/sphere 15485863 atom_type 1 density constant 2500 radius constant 0.0015",
    "fix pts all particletemplate/multisphere 15485863 atom_type 1 density constant 2500 nspheres 2 ntry 100 "
    "spheres 0 0 0 0.001 0.001 0 0 0.001 type 1")

REFUSED = {
    "multisphere": (MULTISPHERE, "particletemplate/multisphere"),
    "rotating_mesh": (SMALL_DECK + "fix mv all move/mesh mesh m rotate origin 0 0 0 axis 0 0 1 period 1\n",
                      "move/mesh"),
    "atom_style": (SMALL_DECK.replace("atom_style      granular", "atom_style      atomic"), "atom_style"),
    "pair_model": (SMALL_DECK.replace("pair_style      gran model hertz", "pair_style      gran model hertz/stiffness"),
                   "model hertz/stiffness"),
    "cohesion": (SMALL_DECK.replace("rolling_friction cdt\npair_coeff", "rolling_friction cdt cohesion sjkr\npair_coeff"),
                 "cohesion sjkr"),
    "fix_on_all": (SMALL_DECK.replace("fix integr all nve/sphere", "fix integr all nve/sphere\nfix fr all freeze"),
                   "fix freeze on group all"),
    "read_data": (SMALL_DECK.replace("run             100\n", "read_data x.data\n", 1), "read_data"),
    "mixed_insertion_groups": (SMALL_DECK.replace("fix integr all nve/sphere",
                                                  "group g type 1\nfix ins2 g insert/pack seed 15485867 "
                                                  "distributiontemplate pdd insert_every once overlapcheck yes "
                                                  "particles_in_region 10 region fill"), "insertion into group"),
}


@pytest.mark.parametrize("case", sorted(REFUSED))
def test_unsupported_feature_exits_2_naming_the_line(tmp_path, case):
    text, feature = REFUSED[case]
    res = convert(tmp_path, text)
    assert res.returncode == 2, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith(f"hybridize: {tmp_path / 'plain.in'}:") and feature in lines[0]
    assert "is not supported by the coupling (" in lines[0]
    line_no = int(lines[0].split(":")[2])
    assert line_no >= 1 and text.splitlines()[line_no - 1].split()[0] in ("fix", "atom_style", "pair_style",
                                                                          "read_data")
    assert not (tmp_path / "hybrid.in").exists()


BAD = {
    "missing_file": (None, [], "nosuch.in"),
    "unbalanced_quote": (SMALL_DECK.replace("run             100\n", 'print "oops\n', 1), [], "unbalanced"),
    "no_create_box": (SMALL_DECK.replace("create_box      2 domain\n", ""), [], "create_box"),
    "no_grains": ("\n".join(ln for ln in SMALL_DECK.splitlines() if "particletemplate" not in ln) + "\n", [],
                  "particletemplate"),
    "short_table": (SMALL_DECK.replace("peratomtypepair 2 0.5 0.6 0.6 0.7", "peratomtypepair 2 0.5 0.6 0.6"), [],
                    "coefficientRestitution"),
    "bad_pin": (SMALL_DECK, ["--pin", "fill=solid"], "--pin"),
    "unknown_pin_region": (SMALL_DECK, ["--pin", "nowhere=discrete"], "nowhere"),
    "at_run_zero": (SMALL_DECK, ["--at-run", "0"], "--at-run"),
    "at_run_past_end": (SMALL_DECK, ["--at-run", "3"], "--at-run"),
    "missing_material": (SMALL_DECK, ["--material", "nosuch.mat"], "--material"),
    "missing_include": (SMALL_DECK.replace("timestep", "include nosuch_inc.in\ntimestep"), [], "nosuch_inc.in"),
    "unknown_option": (SMALL_DECK, ["--frobnicate"], "--frobnicate"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_input_one_line_nonzero(tmp_path, case):
    text, extra, named = BAD[case]
    if text is None:
        res = hybridize(["nosuch.in", "-o", "hybrid.in"], tmp_path)
    else:
        res = convert(tmp_path, text, *extra)
    assert res.returncode == 1, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("hybridize: ") and named in lines[0], res.stderr
    assert not (tmp_path / "hybrid.in").exists()


# ---------------------------------------------------------------- decks that run
def log_rows(res: subprocess.CompletedProcess) -> list[dict[str, float]]:
    return thermo_table(res.stdout)


def test_no_coupling_deck_has_the_plain_physics_on_stock_liggghts(tmp_path):
    """Types, twins, exclusions and the grain group alone change nothing: thermo identical to the digit."""
    res = hybridize([str(DECKS / "pour_box.in"), "-o", "nc.in", "--no-coupling"], tmp_path)
    assert res.returncode == 0, res.stderr
    plain = run(STOCK, ["-in", str(DECKS / "pour_box.in"), "-log", "none"], 1, tmp_path, timeout=170)
    hyb = run(STOCK, ["-in", "nc.in", "-log", "none"], 1, tmp_path, timeout=170)
    assert plain.returncode == 0 and hyb.returncode == 0, hyb.stdout[-2000:]
    rows_plain, rows_hyb = log_rows(plain), log_rows(hyb)
    assert len(rows_plain) >= 10 and rows_plain[-1]["rke"] > 0  # the grains have landed and collide
    assert rows_hyb == rows_plain


def test_hybridized_deck_runs_under_the_hybrid_binary(tmp_path):
    """The how-to's column settles as plain DEM, then the coupler converts the bed's interior: exit 0."""
    res = hybridize([str(DECKS / "hybridize_box.in"), "-o", "hybrid.in"], tmp_path)
    assert res.returncode == 0, res.stderr
    out = run(HYBRID, ["-in", "hybrid.in", "-log", "none", "-var", "nhold", "1000"], 1, tmp_path, timeout=170)
    assert out.returncode == 0, out.stdout[-3000:]
    assert "ERROR" not in out.stdout
    converted = re.search(r"hybridize_coupling hybrid/coupling: step 20001: (\d+) grains homogenized into (\d+) new "
                          r"material points", out.stdout)
    assert converted and int(converted.group(1)) > 0 and int(converted.group(2)) > 0, out.stdout[-3000:]
    grains, points = int(converted.group(1)), int(converted.group(2))
    rows = log_rows(out)
    assert rows[-1]["Step"] == 21000
    after = {r["Atoms"] for r in rows if r["Step"] > 20001}
    # grains of continuum cells leave, those of hybrid cells stay as twins; nothing is lost after it
    assert len(after) == 1 and 3000 - grains + points <= after.pop() < 3000 + points
    # the bed rests: its centre of mass moved 0.06 mm over these 0.02 s; a continuum meeting the grains
    # uncoupled fell through them at about g (2 mm in 0.02 s)
    zcm = {r["Step"]: r["zcm"] for r in rows}
    assert abs(zcm[21000] - zcm[20000]) < 5e-4, (zcm[20000], zcm[21000])


def test_deck_exclusions_are_twinned(tmp_path):
    deck = SMALL_DECK.replace("neigh_modify    delay 0", "neigh_modify    delay 0 exclude type 1 2")
    res = convert(tmp_path, deck, "--no-coupling")
    assert res.returncode == 0, res.stderr
    excluded = set()
    for c in lex_file(tmp_path / "hybrid.in"):
        if c.name == "neigh_modify":
            excluded |= {(int(c.arg(k + 2)), int(c.arg(k + 3))) for k, w in enumerate(c.words)
                         if w.value == "exclude" and c.arg(k + 1) == "type"}
    non_point = {p for p in excluded if 5 not in p}
    assert non_point == {(1, 2), (1, 4), (3, 2), (3, 4)}
    assert "hybrid/coupling" not in (tmp_path / "hybrid.in").read_text()


def test_group_after_the_coupler_is_refused(tmp_path):
    res = convert(tmp_path, SMALL_DECK + "group late region fill\nrun 10\n", "--at-run", "2")
    assert res.returncode == 2 and "group late region after the coupler" in res.stderr, res.stderr


def test_coupler_hoisted_out_of_a_loop_and_an_if(tmp_path):
    """The last run is inside an `if` inside a label/jump loop: the coupler goes before the label, once."""
    loop = ("variable k loop 3\nlabel again\nrun 100\nif \"${k} == 2\" then \"run 50\"\nnext k\n"
            "jump SELF again\n")
    (tmp_path / "plain.in").write_text((DECKS / "pour_box.in").read_text() + loop)
    res = hybridize(["plain.in", "-o", "hybrid.in"], tmp_path)
    assert res.returncode == 0, res.stderr
    out = (tmp_path / "hybrid.in").read_text().splitlines()
    coupling = [k for k, ln in enumerate(out) if "hybrid/coupling" in ln]
    assert len(coupling) == 1 and coupling[0] < out.index("label again") and out.index("variable k loop 3") < coupling[0]
    ran = run(HYBRID, ["-in", "hybrid.in", "-log", "none", "-var", "nsteps", "300"], 1, tmp_path, timeout=170)
    assert ran.returncode == 0, ran.stdout[-3000:]
    assert log_rows(ran)[-1]["Step"] == 300 + 3 * 100 + 50


def test_include_found_with_var_is_kept_as_written(tmp_path):
    """An include that needs no change keeps its ${var} name, so -var still picks the file."""
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "thermo.in").write_text("thermo 50\n")
    deck = SMALL_DECK.replace("run             100\n", "include ${where}/thermo.in\nrun             100\n", 1)
    res = convert(tmp_path, deck)
    assert res.returncode == 2 and "--var" in res.stderr  # no default and no --var: cannot be followed
    res = convert(tmp_path, deck, "--var", "where", "out")
    assert res.returncode == 0, res.stderr
    assert "include ${where}/thermo.in" in (tmp_path / "hybrid.in").read_text().splitlines()


def test_change_inside_an_if_branch_is_refused(tmp_path):
    deck = SMALL_DECK.replace("fix integr all nve/sphere", 'if "1 == 1" then "fix integr all nve/sphere"')
    res = convert(tmp_path, deck)
    assert res.returncode == 2 and "inside an if branch" in res.stderr, res.stderr


def test_template_radius_distribution_turns_enrichment_off_with_a_note(tmp_path):
    deck = SMALL_DECK.replace("radius constant 0.0015", "radius gaussian 0.0015 0.0001")
    res = convert(tmp_path, deck)
    assert res.returncode == 0, res.stderr
    coupling = [c for c in lex_file(tmp_path / "hybrid.in") if c.name == "fix" and c.arg(3) == "hybrid/coupling"][0]
    assert coupling.find("distribution") < 0 and coupling.find("every") < 0
    assert "note:" in res.stderr and "constant radius" in res.stderr


def test_material_file_is_included_and_named(tmp_path):
    (tmp_path / "sand.in").write_text("fix mysand all mpm/material density 1500 youngs 5e6 friction 30\n")
    res = convert(tmp_path, SMALL_DECK, "--material", "sand.in")
    assert res.returncode == 0 and "uncalibrated" not in res.stderr, res.stderr
    text = (tmp_path / "hybrid.in").read_text()
    assert f"include {(tmp_path / 'sand.in').resolve()}" in text and "material mysand " in text
    assert "mpm/material density ${hybridize_rho}" not in text
    (tmp_path / "empty.in").write_text("# nothing\n")
    res = convert(tmp_path, SMALL_DECK, "--material", "empty.in")
    assert res.returncode == 1 and "defines 0 fix mpm/material" in res.stderr
