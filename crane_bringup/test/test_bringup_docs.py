"""The repository documents itself: README parameter tables match the declarations, and nothing cites a path
outside the repository or a paper by an internal number."""
from __future__ import annotations

import re
import subprocess
from pathlib import Path

from crane_bringup import docs_tables

ROOT = Path(__file__).resolve().parents[2]


def test_readme_parameter_tables_match_the_declarations():
    found = docs_tables.tables()
    assert {"sim_node", "planner_node", "estimator_node", "controller_node"} <= set(found), sorted(found)
    bad = docs_tables.out_of_step()
    assert not bad, ("README parameter tables out of step (fix with ./crane shell -c "
                     "\"python -m crane_bringup.docs_tables --write\"): " + "; ".join(f"{k}: {v}" for k, v in bad.items()))


#: a path outside the repository, the design contract it came from, or a paper named by an internal number
OUTSIDE = re.compile(r"\.\./shared|shared/(?:seeds|notes|DESIGN)|DESIGN\.md|\bseeds?/|\bnotes/\d|[Ss]eed 00[0-4]"
                     r"|(?<![\w.\-:/\[,])00[0-4](?!\d|\.\d|\w)")


def test_nothing_cites_outside_the_repository():
    files = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    hits = []
    for name in files:
        path = ROOT / name
        if path.suffix not in (".py", ".md", ".yaml", ".xml", ".msg", ".srv", ".action", ".txt", ".toml", "") \
                or not path.is_file() or name.startswith("bags/") and path.suffix not in (".md",):
            continue
        try:
            text = path.read_text()
        except UnicodeDecodeError:
            continue
        for i, line in enumerate(text.splitlines(), 1):
            if OUTSIDE.search(line) and "test_bringup_docs.py" not in name:
                hits.append(f"{name}:{i}: {line.strip()[:100]}")
    assert not hits, f"{len(hits)} lines cite outside the repo or a paper by number:\n" + "\n".join(hits[:40])


def test_every_package_has_a_readme_that_the_front_page_links():
    """The ROS convention: each package documents itself, and README.md's package map reaches every one."""
    packages = sorted(p.parent.name for p in ROOT.glob("*/package.xml"))
    assert len(packages) >= 12, packages
    missing = [p for p in packages if not (ROOT / p / "README.md").is_file()]
    assert not missing, f"packages without a README.md: {missing}"
    front = (ROOT / "README.md").read_text()
    unlinked = [p for p in packages if f"({p}/README.md)" not in front and f"({p}/)" not in front]
    assert not unlinked, f"README.md's package map does not link: {unlinked}"
    assert len(front.encode()) <= 15_000, f"README.md is {len(front.encode())} bytes (budget 15 kB)"


def test_the_interfaces_readme_names_every_interface_file():
    msgs = ROOT / "crane_msgs"
    text = (msgs / "README.md").read_text()
    files = sorted(f"{d}/{p.name}" for d in ("msg", "srv", "action") for p in (msgs / d).iterdir())
    unnamed = [f for f in files if f"]({f})" not in text]
    assert not unnamed, f"crane_msgs/README.md does not describe: {unnamed}"
