"""Turn a plain LIGGGHTS deck into a hybrid one: types, twins, property tables, groups, coupler.

Type layout: the plain deck's N types keep their numbers; type t + N is the hybrid twin of type t
(Young's modulus x the hybrid weight, every other property copied); type 2N + 1 holds the material
points, which take type 1's properties and touch nothing (neigh_modify exclusions).
Every line the conversion does not need to touch is written byte for byte, so every `-var` of the
plain deck still works. What cannot be converted with certainty is refused (Refusal, exit status 2).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

from .deck import BadDeck, Deck, Refusal, Site, SourceFile, hoist
from ..deck_lexer import Command

HYBRID_WEIGHT = 0.5          # fix hybrid/coupling's default hybrid_weight
GRAIN_GROUP = "hybridize_grains"
MATERIAL_ID = "hybridize_material"
COUPLING_ID = "hybridize_coupling"
ENRICH_SEED = 15485863
INSERTION_STYLES = ("insert/pack", "insert/stream", "insert/rate/region", "pour")
# Fixes that may stay on group `all`: they hold parameters, act on walls, or only measure.
HARMLESS_ON_ALL = ("property/global", "property/atom", "particletemplate/sphere",
                   "particledistribution/discrete", "gravity", "move/mesh", "check/timestep/gran",
                   "print", "ave/time", "ave/histo", "ave/spatial", "massflow/mesh")
REFUSED_FIX_STYLES = {
    "particletemplate/multisphere": "multisphere templates have no twin in the coupling",
    "multisphere": "multisphere bodies have no twin in the coupling",
    "nve/multisphere": "multisphere bodies have no twin in the coupling",
    "particletemplate/superquadric": "only spheres are coupled",
}
REFUSED_COMMANDS = {
    "read_data": "atoms read from a file are not in the grain group, whose membership LIGGGHTS fixes once",
    "read_restart": "a restart file fixes the number of atom types",
    "create_atoms": "atoms made outside an insertion fix are not in the grain group",
    "read_dump": "atoms read from a dump are not in the grain group",
}
PAIR_MODELS = ("hertz", "hooke")


@dataclass
class Options:
    at_run: Optional[int] = None
    pins: list[tuple[str, str]] = field(default_factory=list)
    material: Optional[Path] = None
    no_coupling: bool = False


class FileEdits:
    """Replacements of and insertions around top-level commands of one file."""

    def __init__(self, src: SourceFile):
        self.src = src
        self.replace: dict[int, str] = {}
        self.before: dict[int, list[str]] = {}
        self.after: dict[int, list[str]] = {}

    def __bool__(self) -> bool:
        return bool(self.replace or self.before or self.after)

    def render(self) -> str:
        out = []
        for i, cmd in enumerate(self.src.commands):
            out.extend(self.before.get(i, []))
            text = self.replace.get(i, cmd.physical)
            if not text.endswith("\n") and (self.after.get(i) or i + 1 < len(self.src.commands)):
                text += "\n"
            out.append(text)
            out.extend(self.after.get(i, []))
        return "".join(out)


def replace_words(cmd: Command, new: dict[int, str]) -> str:
    """cmd's physical text with words replaced, every other byte (layout, comment) kept."""
    text = cmd.physical
    for i in sorted(new, reverse=True):
        w = cmd.words[i]
        start, end = cmd.phys_of[w.start], cmd.phys_of[w.end - 1] + 1
        text = text[:start] + new[i] + text[end:]
    return text


def comment_of(cmd: Command) -> str:
    comment = cmd.logical[cmd.code_end:].strip()
    return f"  {comment}" if comment else ""


class Converter:
    def __init__(self, deck: Deck, options: Options):
        self.deck, self.opt = deck, options
        self.edits: dict[int, FileEdits] = {}
        self.notes: list[str] = []
        self.warnings: list[str] = []
        self.extra_vars = 0
        self.twin_vars: dict[int, dict[str, str]] = {}

    # ---------------------------------------------------------------- helpers
    def edits_of(self, cmd: Command) -> FileEdits:
        src = self.deck.source(cmd)
        return self.edits.setdefault(id(src), FileEdits(src))

    def top_index(self, cmd: Command) -> int:
        if cmd.parent is not None:
            raise Refusal(cmd.where(), f"changing '{cmd.name} {cmd.arg(1)}' inside an if branch",
                          "hybridize rewrites top-level commands only")
        return self.deck.source(cmd).index(cmd)

    def set_words(self, cmd: Command, new: dict[int, str]) -> None:
        self.edits_of(cmd).replace[self.top_index(cmd)] = replace_words(cmd, new)

    def resolve_int(self, cmd: Command, i: int, what: str) -> int:
        value = self.deck.vars.substitute(cmd.arg(i))
        try:
            return int(value) if value is not None else int("x")
        except ValueError:
            raise Refusal(cmd.where(), f"{what} {cmd.arg(i)!r}",
                          "it must be an integer known before the deck runs") from None

    def fixes(self) -> list[Command]:
        return [c for c in self.deck.order if c.name == "fix" and len(c.words) >= 4]

    # ---------------------------------------------------------------- checks
    def refuse_unsupported(self) -> None:
        for cmd in self.deck.order:
            if cmd.name in REFUSED_COMMANDS:
                raise Refusal(cmd.where(), cmd.name, REFUSED_COMMANDS[cmd.name])
            if cmd.name == "atom_style" and cmd.arg(1) not in ("granular", "sphere"):
                raise Refusal(cmd.where(), f"atom_style {cmd.arg(1)}", "the coupling needs granular spheres")
            if cmd.name == "pair_style":
                self.check_pair_style(cmd)
            if cmd.name == "neigh_modify" and cmd.find("exclude") > 0 and cmd.arg(cmd.find("exclude") + 1) == "none":
                raise Refusal(cmd.where(), "neigh_modify exclude none",
                              "it would drop the exclusions that keep material points from touching anything")
            if cmd.name != "fix" or len(cmd.words) < 4:
                continue
            style = cmd.arg(3)
            if style in REFUSED_FIX_STYLES or "multisphere" in style:
                raise Refusal(cmd.where(), f"fix {style}", REFUSED_FIX_STYLES.get(style, "multisphere bodies "
                              "have no twin in the coupling"))
            if style.startswith("wall/gran"):
                for words in self.spellings(cmd, 4):
                    self.check_contact_words(cmd, words, f"fix {style}")
            if style in ("mpm/material", "hybrid/coupling"):
                raise Refusal(cmd.where(), f"fix {style} in the plain deck", "the deck is hybrid already")
            if style == "move/mesh" and any(w.value.startswith("rotate") or w.value == "riggle" for w in cmd.words):
                raise Refusal(cmd.where(), "fix move/mesh with a rotation",
                              "the continuum's walls are not rotated with the mesh")
            if style == "property/global" and len(cmd.words) > 5 and cmd.arg(5).startswith("peratomtypepair") \
                    and cmd.arg(5) != "peratomtypepair":
                raise Refusal(cmd.where(), f"property/global {cmd.arg(5)}", "no twin rule for this table")

    def spellings(self, cmd: Command, first: int) -> list[list[str]]:
        """The words from `first` on, for every value a referenced string/index variable may take.

        The contact model is often a string variable set in both branches of an `if`: each is checked.
        A word made of other references is kept as it is written."""
        variants = [[]]
        for w in cmd.words[first:]:
            refs = w.refs()
            if not refs:
                variants = [v + [w.value] for v in variants]
                continue
            values = self.candidates(refs[0]) if len(refs) == 1 and w.value in ("$" + refs[0], "${" + refs[0] + "}") \
                else []
            if not values:  # an equal-style (a number) or unknown variable: it cannot name a model
                variants = [v + [w.value] for v in variants]
                continue
            variants = [v + val.split() for v in variants for val in values]
        return variants

    def candidates(self, name: str) -> list[str]:
        if name in self.deck.vars.fixed:
            return [self.deck.vars.values[name]]
        return [c.arg(3) for c in self.deck.order if c.name == "variable" and c.arg(1) == name
                and c.arg(2) in ("string", "index") and len(c.words) == 4]

    def check_contact_words(self, cmd: Command, words: list[str], what: str) -> None:
        if "model" in words:
            model = words[words.index("model") + 1] if words.index("model") + 1 < len(words) else ""
            if model not in PAIR_MODELS:
                raise Refusal(cmd.where(), f"{what} model {model}",
                              "the twins' weight scaling is known for the hertz and hooke models only")
        elif what == "pair_style gran":
            raise Refusal(cmd.where(), f"{what} without a model", "the contact model must be hertz or hooke")
        if "cohesion" in words and words[words.index("cohesion") + 1:][:1] != ["off"]:
            value = words[words.index("cohesion") + 1] if words.index("cohesion") + 1 < len(words) else ""
            raise Refusal(cmd.where(), f"{what} cohesion {value}",
                          "a twin's cohesion is not scaled by its hybrid weight, so twins would stick too hard")

    def check_pair_style(self, cmd: Command) -> None:
        if cmd.arg(1) != "gran":
            raise Refusal(cmd.where(), f"pair_style {cmd.arg(1)}", "the coupling works with pair_style gran only")
        for words in self.spellings(cmd, 2):
            self.check_contact_words(cmd, words, "pair_style gran")

    # ---------------------------------------------------------------- types
    def find_create_box(self) -> tuple[Command, int]:
        boxes = [c for c in self.deck.order if c.name == "create_box"]
        if not boxes:
            raise BadDeck(f"{self.deck.main.path}: create_box: the deck has no create_box (no grains to couple)")
        if len(boxes) > 1:
            raise Refusal(boxes[1].where(), "a second create_box", "the type layout must be decided once")
        box = boxes[0]
        return box, self.resolve_int(box, 1, "create_box type count")

    def grain_types(self, ntypes: int) -> list[int]:
        types = set()
        for cmd in self.fixes():
            if cmd.arg(3) != "particletemplate/sphere":
                continue
            k = cmd.find("atom_type")
            if k < 0:
                raise BadDeck(f"{cmd.where()}: fix particletemplate/sphere: no atom_type keyword")
            t = self.resolve_int(cmd, k + 1, "atom_type")
            if not 1 <= t <= ntypes:
                raise BadDeck(f"{cmd.where()}: atom_type: value {t} is not a type of create_box {ntypes}")
            types.add(t)
        if not types:
            raise BadDeck(f"{self.deck.main.path}: particletemplate/sphere: the deck defines no grains")
        return sorted(types)

    # ---------------------------------------------------------------- property/global tables
    def base_of(self, t: int) -> int:
        """The plain type whose properties type t takes (twins their original, the point type type 1)."""
        n = self.ntypes
        return t if t <= n else (t - n if t <= 2 * n else 1)

    def scaled_youngs(self, cmd: Command, word: str) -> str:
        """The twin's Young's modulus: a number, or a variable defined just before cmd."""
        try:
            return repr(HYBRID_WEIGHT * float(word))
        except ValueError:
            pass
        if word in self.twin_vars.get(id(cmd), {}):  # the same variable twice: one twin variable
            return self.twin_vars[id(cmd)][word]
        self.extra_vars += 1
        name = f"hybridize_twinE{self.extra_vars}"
        self.edits_of(cmd).before.setdefault(self.top_index(cmd), []).append(
            f"variable {name} equal {HYBRID_WEIGHT}*({word})   # hybridize: twin Young's modulus\n")
        self.twin_vars.setdefault(id(cmd), {})[word] = "${" + name + "}"
        return "${" + name + "}"

    def grow_property(self, cmd: Command) -> None:
        name, kind, n = cmd.arg(4), cmd.arg(5), self.ntypes
        values = [w.text for w in cmd.words[6:]]
        head = " ".join(w.text for w in cmd.words[:6])
        if kind == "peratomtype":
            if len(values) != n:
                raise BadDeck(f"{cmd.where()}: property/global {name}: {len(values)} values for {n} types")
            new = [values[self.base_of(t) - 1] for t in range(1, 2 * n + 2)]
            if name == "youngsModulus":
                new[n:2 * n] = [self.scaled_youngs(cmd, v) for v in values]
            text = f"{head} {' '.join(new)}{comment_of(cmd)}\n"
        elif kind == "peratomtypepair":
            m = self.resolve_int(cmd, 6, f"property/global {name} peratomtypepair size")
            if m != n or len(values) != 1 + n * n:
                raise BadDeck(f"{cmd.where()}: property/global {name}: peratomtypepair {cmd.arg(6)} with "
                              f"{len(values) - 1} values, expected {n} and {n * n} (create_box {n})")
            matrix = values[1:]
            size = 2 * n + 1
            rows = [" ".join(matrix[(self.base_of(i) - 1) * n + self.base_of(j) - 1] for j in range(1, size + 1))
                    for i in range(1, size + 1)]
            # the comment moves to a line of its own: a comment cannot precede a continuation
            text = f"{comment_of(cmd).strip()}\n" if comment_of(cmd) else ""
            text += f"{head} {size} &\n" + " &\n".join("    " + r for r in rows) + "\n"
        else:
            return  # scalar, vector, matrix: not per type
        self.edits_of(cmd).replace[self.top_index(cmd)] = text

    # ---------------------------------------------------------------- groups
    def choose_grain_group(self) -> tuple[str, bool]:
        """(group, new): the insertion fixes' own group, or a new one when they insert into all."""
        groups = {c.arg(2) for c in self.fixes() if c.arg(3) in INSERTION_STYLES}
        if len(groups) > 1:
            c = next(c for c in self.fixes() if c.arg(3) in INSERTION_STYLES and c.arg(2) != "all")
            raise Refusal(c.where(), f"insertion into group {c.arg(2)} beside insertion into "
                          f"{', '.join(sorted(groups - {c.arg(2)}))}",
                          "LIGGGHTS groups are static, so one grain group must hold every inserted grain")
        if not groups:
            raise BadDeck(f"{self.deck.main.path}: insertion: the deck inserts no grains "
                          f"(no fix {', '.join(INSERTION_STYLES)})")
        group = groups.pop()
        return (GRAIN_GROUP, True) if group == "all" else (group, False)

    def wall_meshes(self) -> set[str]:
        """Ids of the mesh/surface fixes some wall/gran uses (the others are insertion faces)."""
        ids = set()
        for c in self.fixes():
            k = c.find("meshes")
            if c.arg(3).startswith("wall/gran") and k > 0:
                ids.update(w.value for w in c.words[k + 1:] if not w.value.replace(".", "").isdigit())
        return ids

    def move_fixes_to_grains(self) -> None:
        """Integrators, insertion, primitive walls and wall meshes off group all onto the grains."""
        walls = self.wall_meshes()
        for cmd in self.fixes():
            if cmd.arg(2) != "all":
                continue
            style = cmd.arg(3)
            mesh_wall = style.startswith("wall/gran") and cmd.find("mesh") > 0
            if style.startswith("mesh/surface") and cmd.arg(1) not in walls:
                continue  # an insertion face: grains never touch it
            if style in INSERTION_STYLES or style.startswith("nve") or style.startswith("mesh/surface") \
                    or (style.startswith("wall/gran") and not mesh_wall):
                self.set_words(cmd, {2: self.grain_group})
            elif not (mesh_wall or style in HARMLESS_ON_ALL):
                raise Refusal(cmd.where(), f"fix {style} on group all",
                              "it would act on the material points too; put it on the grains' group")

    def type_lines(self) -> list[str]:
        n, point = self.ntypes, 2 * self.ntypes + 1
        excl = " ".join(f"exclude type {point} {t}" for t in range(1, point + 1))
        twins = f"types {n + 1}-{2 * n} are the hybrid twins of 1-{n}" if n > 1 else f"type {n + 1} is the hybrid twin of 1"
        lines = [f"# hybridize: {twins}, type {point} the material points, which touch nothing\n",
                 f"neigh_modify    {excl}\n"]
        # Atoms come from insertion fixes only (the rest is refused), so the group is empty here. The
        # deck's own grain group is defined this early too, so that fixes moved off `all` can name it;
        # its own later definition adds the same atoms as in the plain deck.
        members = " ".join(str(t) for t in range(1, 2 * n + 1))
        lines.append(f"group           {self.grain_group} type {members}   # hybridize: grains and their twins\n")
        lines.append("soft_particles  yes   # hybridize: the twins' Young's modulus may be below LIGGGHTS's SI limit\n")
        return lines

    def twin_exclusions(self) -> None:
        """The deck's own `neigh_modify exclude type I J` also for the twins of I and J."""
        n = self.ntypes
        for cmd in [c for c in self.deck.order if c.name == "neigh_modify"]:
            pairs = []
            for k, w in enumerate(cmd.words):
                if w.value == "exclude" and cmd.arg(k + 1) == "type":
                    pairs.append((self.resolve_int(cmd, k + 2, "exclude type"),
                                  self.resolve_int(cmd, k + 3, "exclude type")))
            extra = [(a, b) for i, j in pairs for a in (i, i + n) for b in (j, j + n) if (a, b) != (i, j)]
            if extra:
                words = " ".join(f"exclude type {a} {b}" for a, b in extra)
                self.edits_of(cmd).after.setdefault(self.top_index(cmd), []).append(
                    f"neigh_modify    {words}   # hybridize: the same exclusions for the twins\n")

    def refuse_after_coupler(self, site: Site) -> None:
        """Commands after the coupler that could take material points in with the grains."""
        for cmd in self.deck.order[self.deck.position(site.command):]:
            if cmd.name == "group" and cmd.arg(2) not in ("delete", "clear"):
                raise Refusal(cmd.where(), f"group {cmd.arg(1)} {cmd.arg(2)} after the coupler",
                              "a group made once material points exist may hold them")
            if cmd.name in ("velocity", "set", "displace_atoms") and cmd.arg(1) == "all":
                raise Refusal(cmd.where(), f"{cmd.name} all after the coupler", "it would change the material "
                              "points too")

    # ---------------------------------------------------------------- the coupler
    def insertion_distribution(self) -> Optional[Command]:
        """The particledistribution/discrete the insertion fixes use, if there is exactly one."""
        ids = set()
        for c in self.fixes():
            if c.arg(3) in INSERTION_STYLES and c.find("distributiontemplate") > 0:
                ids.add(c.arg(c.find("distributiontemplate") + 1))
        dists = [c for c in self.fixes() if c.arg(3) == "particledistribution/discrete" and c.arg(1) in ids]
        return dists[0] if len(ids) == 1 and dists else None

    def templates(self) -> dict[str, Command]:
        return {c.arg(1): c for c in self.fixes() if c.arg(3) == "particletemplate/sphere"}

    @staticmethod
    def template_value(tpl: Command, keyword: str) -> tuple[str, str]:
        """(distribution, representative value) of a template's radius or density."""
        k = tpl.find(keyword)
        if k < 0:
            raise BadDeck(f"{tpl.where()}: fix particletemplate/sphere: no {keyword} keyword")
        kind = tpl.arg(k + 1)
        if kind == "constant":
            return kind, tpl.words[k + 2].text
        if kind in ("gaussian", "uniform"):  # mean, or the middle of the range
            a, b = tpl.words[k + 2].text, tpl.words[k + 3].text
            return kind, a if kind == "gaussian" else f"0.5*({a}+{b})"
        raise BadDeck(f"{tpl.where()}: fix particletemplate/sphere: {keyword} {kind!r} is not constant, "
                      "gaussian or uniform")

    def enrichment_keywords(self) -> str:
        """Re-conversion as material flows, from the insertion's distribution, when it can be used."""
        dist = self.insertion_distribution()
        if dist is None:
            self.notes.append("no single particledistribution/discrete feeds the insertion: the coupler converts "
                              "at the start of the run only (every 0)")
            return ""
        tpl_ids = [w.value for w in dist.words[6::2]]
        tpls = self.templates()
        if any(t not in tpls or self.template_value(tpls[t], "radius")[0] != "constant" for t in tpl_ids):
            self.notes.append(f"distribution {dist.arg(1)} has a template without a constant radius, which "
                              "enrichment cannot draw: the coupler converts at the start of the run only")
            return ""
        return f" every 1000 distribution {dist.arg(1)} seed {ENRICH_SEED}"

    def coupler_lines(self) -> list[str]:
        # Lengths and walls are the coupler's own defaults (d from the distribution or the grains present),
        # printed at its definition: one rule, in one place.
        lines = ["# ---------------------------------------------------------------- hybridize: the coupling\n"]
        lines += self.material_lines(list(self.templates().values())[0])
        n, point = self.ntypes, 2 * self.ntypes + 1
        twins = " ".join(f"twin {t} {t + n}" for t in self.grains)
        pins = "".join(f" pin {region} {label}" for region, label in self.opt.pins)
        lines.append(f"fix {COUPLING_ID} all hybrid/coupling material {self.material_id} ppc 2 point_type {point} "
                     f"{twins} &\n    oracle distance{pins}{self.enrichment_keywords()}\n")
        return lines

    def material_lines(self, tpl: Command) -> list[str]:
        if self.opt.material is not None:
            return [f"include {self.opt.material}   # hybridize: the calibrated continuum\n"]
        self.warnings.append("the continuum material (fix mpm/material) is an uncalibrated default; "
                             "measure it for these grains and pass --material FILE")
        density = self.template_value(tpl, "density")[1]
        first = self.grains[0]
        props = self.peratomtype_words()
        youngs, poisson = props["youngsModulus"][first - 1], props["poissonsRatio"][first - 1]
        return ["# hybridize: DEFAULT continuum, NOT calibrated for these grains: bulk density 0.6 x the grain\n",
                "# density, half the grains' Young's modulus, the plane-shear friction of the project's own\n",
                "# grains. Measure the bed's density, plane-shear friction and confined modulus and replace them.\n",
                f"variable hybridize_rho equal 0.6*({density})\n",
                f"variable hybridize_E equal 0.5*({youngs})\n",
                f"fix {MATERIAL_ID} all mpm/material density ${{hybridize_rho}} youngs ${{hybridize_E}} "
                f"poisson {poisson} shear_friction 0.339\n"]

    def peratomtype_words(self) -> dict[str, list[str]]:
        out = {}
        for c in self.fixes():
            if c.arg(3) == "property/global" and c.arg(5) == "peratomtype":
                out[c.arg(4)] = [w.text for w in c.words[6:]]
        for name in ("youngsModulus", "poissonsRatio"):
            if name not in out:
                raise BadDeck(f"{self.deck.main.path}: property/global: no {name} peratomtype")
        return out

    def material_fix_id(self) -> str:
        if self.opt.material is None:
            return MATERIAL_ID
        try:
            from ..deck_lexer import lex_file
            cmds = lex_file(self.opt.material)
        except OSError as e:
            raise BadDeck(f"--material: cannot read {self.opt.material}: {e.strerror}") from None
        ids = [c.arg(1) for c in cmds if c.name == "fix" and c.arg(3) == "mpm/material"]
        if len(ids) != 1:
            raise BadDeck(f"--material: {self.opt.material} defines {len(ids)} fix mpm/material, expected one")
        return ids[0]

    def coupler_site(self) -> Site:
        runs = [c for c in self.deck.order if c.name == "run"]
        if not runs:
            raise BadDeck(f"{self.deck.main.path}: run: the deck has no run command")
        k = self.opt.at_run if self.opt.at_run is not None else len(runs)
        if not 1 <= k <= len(runs):
            raise BadDeck(f"--at-run: value {k} is not between 1 and the deck's {len(runs)} run commands")
        return hoist(self.deck, runs[k - 1])

    def check_pins(self, site: Site) -> None:
        limit = self.deck.position(site.command)
        regions = {c.arg(1) for c in self.deck.order[:limit] if c.name == "region"}
        for region, _ in self.opt.pins:
            if region not in regions:
                raise BadDeck(f"--pin: region {region!r} is not defined before the coupler's run")

    # ---------------------------------------------------------------- the whole conversion
    def convert(self) -> None:
        self.refuse_unsupported()
        box, self.ntypes = self.find_create_box()
        self.grains = self.grain_types(self.ntypes)
        self.grain_group, self.new_group = self.choose_grain_group()
        self.set_words(box, {1: str(2 * self.ntypes + 1)})
        self.edits_of(box).after.setdefault(self.top_index(box), []).extend(self.type_lines())
        for cmd in self.fixes():
            if cmd.arg(3) == "property/global":
                self.grow_property(cmd)
        self.move_fixes_to_grains()
        self.twin_exclusions()
        if self.opt.no_coupling:
            return
        self.material_id = self.material_fix_id()
        site = self.coupler_site()
        self.check_pins(site)
        self.refuse_after_coupler(site)
        edits = self.edits.setdefault(id(site.file), FileEdits(site.file))
        edits.before.setdefault(site.index, []).extend(self.coupler_lines())

    def outputs(self, out: Path) -> dict[Path, str]:
        """Text of every file to write: the main deck at `out`, rewritten includes beside it."""
        names: dict[int, Path] = {id(self.deck.main): out}
        changed = True
        while changed:  # an include that is rewritten makes its include line change too
            changed = False
            for key, edits in list(self.edits.items()):
                if key in names or not edits:
                    continue
                src = edits.src
                name = out.with_name(f"{out.stem}.{src.path.stem}{src.path.suffix or '.in'}")
                while name in names.values():  # two included files of one name
                    name = name.with_name(f"{name.stem}_{len(names)}{name.suffix}")
                names[key] = name
                for site in src.include_sites:
                    if "$" in site.arg(1):
                        raise Refusal(site.where(), f"include {site.arg(1)}", "the included file needs changes "
                                      "and its name depends on a variable, so the copy cannot be chosen")
                    self.set_words(site, {1: str(names[key].resolve())})
                changed = True
        if id(self.deck.main) not in self.edits:
            self.edits[id(self.deck.main)] = FileEdits(self.deck.main)
        return {names[key]: e.render() for key, e in self.edits.items() if key in names}


def hybridize(plain: Path, out: Path, options: Options, overrides: dict[str, str],
              cwd: Path) -> tuple[list[str], list[str]]:
    """Write the hybrid deck; returns (warnings, notes). Raises Refusal, BadDeck, DeckSyntaxError."""
    if not plain.is_file():
        raise BadDeck(f"PLAIN.in: {plain} is not a file")
    deck = Deck(plain, overrides, cwd)
    conv = Converter(deck, options)
    conv.convert()
    files = conv.outputs(out)
    for path, text in files.items():
        path.write_text(text)
    return conv.warnings, conv.notes
