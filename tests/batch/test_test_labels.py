"""Every CTest test carries exactly one tier label, `unit` or `integration`
(docs/development.md, "Test tiers"): `make check` runs `ctest -L '^unit$'`, so
a test registered without a label would silently fall out of it, and one with
both would slow it down. Reads the build folder's own list (OSS_BUILD_DIR,
`ctest -N --show-only=json-v1`); pure Python, no Blender, about a second."""

import json
import os
import shutil
import subprocess
import tempfile

import pytest

TIERS = ("unit", "integration")
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BUILD_DIR = os.environ.get("OSS_BUILD_DIR") or os.path.join(ROOT, "build")
CTEST = os.environ.get("OSS_CTEST") or shutil.which("ctest") or "ctest"


def listed(build_dir=BUILD_DIR):
    """The tests CTest would run in build_dir, as json-v1's test objects.
    CTest asks a copy of build_dir's CTestTestfile.cmake tree: even `ctest -N`
    rewrites the build's Testing/Temporary/LastTest.log, which the CTest run
    this test is part of is still writing (and `make test`'s
    tools/test-counts reads)."""
    with tempfile.TemporaryDirectory() as copy:
        for folder, _, names in os.walk(build_dir):
            if "CTestTestfile.cmake" in names:
                into = os.path.join(copy, os.path.relpath(folder, build_dir))
                os.makedirs(into, exist_ok=True)
                shutil.copy(os.path.join(folder, "CTestTestfile.cmake"), into)
        out = subprocess.run([CTEST, "-N", "--show-only=json-v1"], cwd=copy, capture_output=True,
                             text=True, check=True, timeout=120).stdout
    return json.loads(out)["tests"]


def labels(test):
    """A json-v1 test's LABELS (its own and its folder's), as a list."""
    for prop in test.get("properties", []):
        if prop["name"] == "LABELS":
            value = prop["value"]
            return [value] if isinstance(value, str) else list(value)
    return []


def tier_problems(tests):
    """One line per test whose labels hold no tier or both tiers."""
    problems = []
    for test in tests:
        tiers = [t for t in TIERS if t in labels(test)]
        if len(tiers) != 1:
            hint = " (a GoogleTest executable that is not built: build first)" if \
                test["name"].endswith("_NOT_BUILT") else ""
            problems.append(f"{test['name']}: labels {labels(test) or 'none'}, want exactly one of "
                            f"{', '.join(TIERS)}{hint}")
    return problems


def _test(name, *label_list):
    props = [{"name": "LABELS", "value": list(label_list)}] if label_list else []
    return {"name": name, "properties": props + [{"name": "TIMEOUT", "value": 60.0}]}


def test_a_test_without_a_tier_or_with_both_is_reported():
    tests = [_test("a.unit", "unit"), _test("a.web", "integration", "web"), _test("a.none"),
             _test("a.web_only", "web"), _test("a.both", "unit", "integration"),
             {"name": "a.no_properties"}, {"name": "a.string", "properties": [{"name": "LABELS", "value": "unit"}]}]
    problems = tier_problems(tests)
    assert [p.split(":")[0] for p in problems] == ["a.none", "a.web_only", "a.both", "a.no_properties"]
    assert "labels none, want exactly one of unit, integration" in problems[0]


def test_every_test_of_the_build_has_exactly_one_tier():
    if not os.path.isfile(os.path.join(BUILD_DIR, "CTestTestfile.cmake")):
        pytest.skip(f"no configured build folder at {BUILD_DIR} (set OSS_BUILD_DIR)")
    tests = listed()
    names = {t["name"] for t in tests}
    # The list is the real one: this test is in it, and so are both tiers.
    assert "batch.test_labels" in names, sorted(names)
    assert {t for test in tests for t in labels(test)} >= set(TIERS)
    problems = tier_problems(tests)
    assert not problems, "tests without exactly one tier label (tests/*/CMakeLists.txt):\n" + "\n".join(problems)
