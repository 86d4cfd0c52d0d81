"""scripts/results_table.py writes the table a sweep's files give, with means and counts computed by
hand here from a three-run fixture, and every table in docs/results/ is what its own command writes."""

import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

SOURCE = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(SOURCE / "scripts"))
import results_table  # noqa: E402

FIXTURE = Path(__file__).resolve().parent / "fixture_topple"


def test_topple_rows_and_summary_match_hand_computed_values():
    text = results_table.render(str(FIXTURE), "topple", "Fixture", "", "-j 2", "")
    lines = text.splitlines()
    # Rebuilt from the manifest: base relative to the sweep's source tree (its runner's), the common
    # override, the seed axis as a range; -j 2 as given.
    assert ("Sweep: `skillab sweep configs/experiment/topple.yaml output.figures=false "
            "'seed=range(100,103)' -j 2`") in lines
    rows = [l for l in lines if re.match(r"\| 10\d ", l)]
    # Seed 100: 0.95 >= 0.9 and 0.95 - 0.70 = 0.25 >= 0.1: good. Seed 101: 0.92 - 0.85 = 0.07 < 0.1:
    # not good. Seed 102: the module encodes hand_closed, not cup_toppled: not good.
    assert rows == [
        "| 100 | cup_toppled | 0.950 | 0.700 | yes | 90 % | 10 % | 60 | 150 |",
        "| 101 | cup_toppled | 0.920 | 0.850 | no | 80 % | 20 % | 90 | 160 |",
        "| 102 | hand_closed | 0.600 | 0.700 | no | 45 % | 15 % | 120 | 170 |",
    ]
    # Means by hand: skill (0.90 + 0.80 + 0.45) / 3 = 0.717; walk 0.45 / 3 = 0.15;
    # wall (60.4 + 90 + 119.6) / 3 = 90; memory (150 + 160.2 + 169.8) / 3 = 160.
    assert "- runs ok: 3 of 3" in lines
    assert "- good cup_toppled or cup_toppled|cup_displaced module: 1 of 3" in lines
    assert "- skill success: 72 % (min 45 %, max 90 %); ≥ 80 % on 2, ≥ 90 % on 1" in lines
    assert "- random walk from the same starts: 15 % (min 10 %, max 20 %)" in lines
    assert "- wall time: 90 s (min 60 s, max 120 s)" in lines
    assert "- peak memory: 160 MB (min 150 MB, max 170 MB)" in lines


def test_a_topple_module_that_also_reads_a_displaced_cup_is_judged_on_its_own_expression(tmp_path):
    (tmp_path / "sweep.json").write_text((FIXTURE / "sweep.json").read_text())
    csv = (FIXTURE / "results.csv").read_text().splitlines()
    head = csv[0] + ",abstractions.0.pose_hand"
    # Seed 100: cup_toppled|cup_displaced at 0.97, its own cell x hand 0.72: 0.25 above, good (its
    # cup_toppled columns, 0.95 / 0.70, are shown as they are). Seed 101: the same expression at 0.95
    # over 0.90: 0.05 above, not good. Seed 102: cup_grasped|cup_displaced is not a topple: not good.
    rows = [
        "0000,100,ok,0,60.4,,cup_toppled|cup_displaced,0.97,0.95,0.7,0.9,0.1,150,0.72",
        "0001,101,ok,0,90,,cup_toppled|cup_displaced,0.95,0.92,0.85,0.8,0.2,160.2,0.90",
        "0002,102,ok,0,119.6,,cup_grasped|cup_displaced,0.99,0.6,0.7,0.45,0.15,169.8,0.5",
    ]
    (tmp_path / "results.csv").write_text("\n".join([head] + rows) + "\n")
    lines = results_table.render(str(tmp_path), "topple", "", "", "", "").splitlines()
    assert "| 100 | cup_toppled\\|cup_displaced | 0.950 | 0.700 | yes | 90 % | 10 % | 60 | 150 |" in lines
    assert "| 101 | cup_toppled\\|cup_displaced | 0.920 | 0.850 | no | 80 % | 20 % | 90 | 160 |" in lines
    assert "- good cup_toppled or cup_toppled|cup_displaced module: 1 of 3" in lines


def test_a_failed_run_is_listed_and_left_out_of_the_means(tmp_path):
    (tmp_path / "sweep.json").write_text((FIXTURE / "sweep.json").read_text())
    csv = (FIXTURE / "results.csv").read_text().splitlines()
    csv[3] = "0002,102,failed,1,3,bad thing,,,,,,,"
    (tmp_path / "results.csv").write_text("\n".join(csv) + "\n")
    lines = results_table.render(str(tmp_path), "topple", "", "", "", "").splitlines()
    assert "| 102 | failed: bad thing | | | | | | | |" in lines
    assert "- runs ok: 2 of 3" in lines
    # (0.90 + 0.80) / 2 = 0.85; wall (60.4 + 90) / 2 = 75.2.
    assert "- skill success: 85 % (min 80 %, max 90 %); ≥ 80 % on 2, ≥ 90 % on 1" in lines
    assert "- wall time: 75 s (min 60 s, max 90 s)" in lines


def test_the_same_files_give_the_same_bytes_and_the_command_says_how():
    a = results_table.render(str(FIXTURE), "topple", "T", "a note", "", "out.md")
    b = results_table.render(str(FIXTURE), "topple", "T", "a note", "", "out.md")
    assert a == b
    assert ("Table: `python3 scripts/results_table.py " + shlex.quote(str(FIXTURE))
            + " --layout topple --title T --note 'a note' --out out.md` (written by it; do not edit)"
            ) in a.splitlines()


def test_a_directory_without_results_is_refused_with_its_path(tmp_path):
    (tmp_path / "sweep.json").write_text((FIXTURE / "sweep.json").read_text())
    r = subprocess.run([sys.executable, str(SOURCE / "scripts" / "results_table.py"), str(tmp_path),
                        "--layout", "topple"], capture_output=True, text=True)
    assert r.returncode == 2
    assert str(tmp_path / "results.csv") in r.stderr and "missing" in r.stderr


NOT_TABLES = {"README.md", "speed.md"}  # the index, and benchmarks with their own commands


def tables_in_docs():
    return sorted(p for p in (SOURCE / "docs" / "results").glob("*.md") if p.name not in NOT_TABLES)


def test_docs_results_has_tables():
    assert len(tables_in_docs()) >= 1


@pytest.mark.parametrize("page", tables_in_docs(), ids=lambda p: p.name)
def test_each_table_in_docs_results_is_what_its_command_writes(page, monkeypatch):
    text = page.read_text()
    m = re.search(r"^Table: `(python3 scripts/results_table.py [^`]*)`", text, re.M)
    assert m, f"{page}: no 'Table: `python3 scripts/results_table.py ...`' line"
    argv = shlex.split(m.group(1))[2:]
    assert "--out" in argv and argv[argv.index("--out") + 1] == str(page.relative_to(SOURCE))
    monkeypatch.chdir(SOURCE)
    ap_args = dict(layout=None, title="", note="", sweep_flags="", out="")
    it = iter(argv[1:])
    for flag in it:
        ap_args[flag[2:].replace("-", "_")] = next(it)
    assert results_table.render(argv[0], ap_args["layout"], ap_args["title"], ap_args["note"],
                                ap_args["sweep_flags"], ap_args["out"]) == text


def test_the_readme_quotes_the_main_job_from_its_results_page():
    # README.md's lines between the markers are quoted from the page the first marker names, verbatim,
    # so the main job's figures have one source.
    readme = (SOURCE / "README.md").read_text()
    m = re.search(r"<!-- quoted from (docs/results/[\w.]+) -->\n(.*?)\n<!-- end of quote -->", readme, re.S)
    assert m, "README.md has no quoted block of a results page"
    page = (SOURCE / m.group(1)).read_text().splitlines()
    quoted = [l for l in m.group(2).splitlines() if l.strip()]
    assert quoted
    for line in quoted:
        assert line in page, f"README.md quotes {line!r}, which {m.group(1)} does not say"


def test_a_copy_of_the_sweep_gives_the_same_table_without_the_source_path(tmp_path):
    # --copy-to strips the source tree the sweep ran from (/src/skillab, its runner's) from the files.
    results_table.copy_sweep(FIXTURE, tmp_path / "copy")
    manifest = (tmp_path / "copy" / "sweep.json").read_text()
    assert "/src/skillab" not in manifest and '"base": "configs/experiment/topple.yaml"' in manifest
    a = results_table.render(str(FIXTURE), "topple", "T", "", "", "").splitlines()
    b = results_table.render(str(tmp_path / "copy"), "topple", "T", "", "", "").splitlines()
    # Everything but the line naming the table's own input is the same.
    assert [l for l in a if not l.startswith("Table:")] == [l for l in b if not l.startswith("Table:")]


def test_curious_rows_and_counts_match_hand_computed_values():
    # Two runs with one unlearnable option (static, kind noise): seed 0 has both modules and static at
    # 5 % (< 10 %); seed 5 has one module, 0.95 - 0.90 = 0.05 < 0.1 above cell x hand (not good) and
    # static at 20 %.
    lines = results_table.render(str(Path(__file__).resolve().parent / "fixture_curious"), "curious",
                                 "", "", "", "").splitlines()
    assert ("Sweep: `skillab sweep configs/experiment/curious.yaml simulator=grid seed=0,5`") in lines
    assert ("| seed | 1st module | agreement | option | good | skill 1 | 2nd module | agreement | option "
            "| skill 2 | static share after 1st | wall s |") in lines
    assert ("| 0 | cup_toppled | 0.970 | random_walk | yes | 100 % | cup_toppled\\|cup_grasped | 0.990 "
            "| explore_cup | 50 % | 5 % | 20 |") in lines
    assert "| 5 | cup_toppled | 0.950 | random_walk | no | 90 % | none | – | – | – | 20 % | 40 |" in lines
    assert "- 1st module cup_toppled: 2 of 2, cup_toppled|cup_displaced: 0 (good: 1)" in lines
    assert "- 2nd module frozen: 1 of 2: cup_toppled\\|cup_grasped on 1" in lines
    assert "- every unlearnable option under 10 % of the iterations after the 1st module: 1 of 2" in lines
    assert "- wall time: 30 s (min 20 s, max 40 s)" in lines
