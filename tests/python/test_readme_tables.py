"""The generated tables of docs/parameters.md (plugin/readme_tables.py)
match their sources: the core's parameter table and the add-on's inputs."""

import os
import subprocess
import sys

ROOT = os.environ.get("OSS_SOURCE_DIR") or os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(ROOT, "plugin", "readme_tables.py")
PAGE = os.path.join(ROOT, "docs", "parameters.md")
sys.path.insert(0, os.path.join(ROOT, "plugin"))

import oss  # noqa: E402
import readme_tables  # noqa: E402


def test_the_readme_tables_are_current():
    p = subprocess.run([sys.executable, SCRIPT, "--check", PAGE],
                       capture_output=True, text=True, env=dict(os.environ))
    assert p.returncode == 0, p.stderr


def test_a_changed_row_makes_the_readme_stale(tmp_path):
    # The check fails on a table that no longer matches its source.
    readme = tmp_path / "parameters.md"
    current = readme_tables.render(open(PAGE, encoding="utf-8").read())
    readme.write_text(current.replace("`alpha_x` | float", "`alpha_x` | colour", 1), encoding="utf-8")
    p = subprocess.run([sys.executable, SCRIPT, "--check", str(readme)], capture_output=True, text=True)
    assert p.returncode == 1 and "stale" in p.stderr
    assert readme.read_text(encoding="utf-8") != current  # --check writes nothing


def test_every_row_and_input_is_in_the_tables():
    text = readme_tables.parameter_table()
    for row in oss.param_table():
        assert f"| `{row['name']}` |" in text
    inputs = readme_tables.input_table()
    for spec in readme_tables.params.light_sockets() + readme_tables.params.shading_sockets():
        assert f"| `{spec.name}` |" in inputs


def test_missing_markers_are_a_clear_error(tmp_path):
    readme = tmp_path / "parameters.md"
    readme.write_text("no tables here\n", encoding="utf-8")
    p = subprocess.run([sys.executable, SCRIPT, str(readme)], capture_output=True, text=True)
    assert p.returncode == 2 and "needs one" in p.stderr and readme.read_text() == "no tables here\n"
