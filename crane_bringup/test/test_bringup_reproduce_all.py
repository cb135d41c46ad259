"""reproduce_all's report: every row with the printed value, ours, the deviation and pass/fail; a package
without a reproduce executable is listed as not run; the CLI refuses unknown packages with exit 2."""
import subprocess
import sys

from crane_bringup.reproduce_all import markdown

ROWS = [{"source": "[hoang2014] Table 1", "quantity": "N=3 ZV a_0", "paper": 0.1138, "expected": 0.1138,
         "ours": 0.11377, "tolerance": 6e-5, "unit": "m/s^2", "provenance": "printed", "ok": True,
         "why": "4 decimals"},
        {"source": "[kress] eq. 17", "quantity": "notch depth", "paper": None, "expected": 0.5, "ours": 0.7,
         "tolerance": 0.01, "unit": "-", "provenance": "derived", "ok": False, "why": "x"}]


def test_markdown_has_values_deviation_and_verdicts():
    md = markdown([{"package": "crane_planner", "rows": ROWS, "error": "", "seconds": 1.0},
                   {"package": "crane_estimator", "rows": [], "error": "no reproduce executable", "seconds": 0.0}])
    assert "**1/2 rows within their tolerance.**" in md
    line = next(x for x in md.splitlines() if "N=3 ZV a_0" in x)
    cells = [c.strip() for c in line.strip("|").split("|")]
    assert cells[3] == "0.1138" and cells[5] == "0.11377 m/s^2" and cells[6] == "-3e-05" and cells[8] == "pass"
    line = next(x for x in md.splitlines() if "notch depth" in x)
    cells = [c.strip() for c in line.strip("|").split("|")]
    assert cells[3] == "–" and cells[6] == "+0.2" and cells[8] == "**FAIL**"
    assert "## crane_estimator\n\nNot run: no reproduce executable." in md


def test_unknown_package_exits_2(tmp_path):
    out = subprocess.run([sys.executable, "-c", "import sys; from crane_bringup.reproduce_all import main; "
                          "sys.exit(main())", "--packages", "crane_nope", "--out", str(tmp_path / "r.md")],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 2 and "crane_nope" in out.stderr and not (tmp_path / "r.md").exists()
