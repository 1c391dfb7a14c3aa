"""The ctypes module opens an instance with the plugin registered, runs commands and reads results."""
import textwrap

import pytest

from conftest import BUILD, DECKS, SOURCE, run

SCRIPT = textwrap.dedent("""
    import json, sys
    sys.path.insert(0, {pypath!r})
    import liggghts_hybrid as lh
    with lh.Liggghts(["-log", "none", "-screen", "/dev/null", "-var", "nsteps", "500"]) as lmp:
        lmp.file({deck!r})
        lmp.command("variable t equal time")
        lmp.command("compute ke_total all ke")
        out = dict(rank=lh.rank(), nprocs=lh.nprocs(), natoms=lmp.natoms, step=lmp.step,
                   time=lmp.variable("t"), ke=lmp.compute_scalar("ke_total"),
                   version=lh.version(), styles=lh.styles())
        lmp.command("run 100")
        out["step_after"] = lmp.step
    if out["rank"] == 0:
        print("RESULT " + json.dumps(out))
""")


@pytest.mark.parametrize("np", [1, 2])
def test_ctypes_driver_runs_a_deck(workdir, np):
    script = workdir / "drive.py"
    script.write_text(SCRIPT.format(pypath=str(SOURCE / "python"), deck=str(DECKS / "pour_box.in")))
    res = run(str(script), [], np, workdir, timeout=300, python=True)
    assert res.returncode == 0, res.stdout + res.stderr
    import json
    lines = [l for l in res.stdout.splitlines() if l.startswith("RESULT ")]
    assert len(lines) == 1, res.stdout
    out = json.loads(lines[0][len("RESULT "):])
    assert out["nprocs"] == np
    assert out["natoms"] == 600
    assert out["step"] == 500 and out["step_after"] == 600
    assert out["time"] == pytest.approx(500 * 2e-5, rel=1e-12)
    assert out["ke"] > 0.0  # grains are falling
    assert out["version"] == "0.1.0"
