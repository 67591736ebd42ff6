"""README.md and docs/*.md point at things that exist: every relative link
(and its #anchor, on a Markdown page) resolves, and every repository path
named in backticks (`compare/oss_compare/worker.py`,
`tests/blender/test_groundtruth.py`, `oss/fit.h` under core/include) is a file
or folder of the tree. Pure Python, no build, no Blender."""

import fnmatch
import os
import re

import pytest

ROOT = os.environ.get("OSS_SOURCE_DIR") or os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

LINK = re.compile(r"!?\[(?:[^\]\[]|\[[^\]]*\])*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
CODE = re.compile(r"(`+)(.+?)\1", re.S)
FENCE = re.compile(r"^(```|~~~).*?^\1[^\n]*$", re.S | re.M)
HEADING = re.compile(r"^#{1,6}\s+(.*?)\s*#*\s*$", re.M)
# A path as the docs write one: no spaces, no wildcards or placeholders.
PATHLIKE = re.compile(r"^[A-Za-z0-9_.+-]+(/[A-Za-z0-9_.+-]+)*/?$")


def pages(root=ROOT):
    """README.md and every docs/*.md, as paths relative to root."""
    docs = os.path.join(root, "docs")
    names = sorted(f for f in os.listdir(docs) if f.endswith(".md")) if os.path.isdir(docs) else []
    return ["README.md"] + [os.path.join("docs", f) for f in names]


def _prose(text):
    """The page without its fenced code blocks (shell lines, Python, JSON)."""
    return FENCE.sub("", text)


def slug(heading):
    """GitHub's anchor of a heading: lower case, code marks and punctuation
    dropped, spaces to hyphens."""
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", heading)  # a link's text
    text = text.strip().lower().replace("`", "")
    text = "".join(c for c in text if c.isalnum() or c in " -_")
    return text.replace(" ", "-")


def anchors(path):
    """The anchors of a Markdown page's headings (repeats get -1, -2, ...)."""
    seen, out = {}, set()
    with open(path, encoding="utf-8") as f:
        for heading in HEADING.findall(_prose(f.read())):
            s = slug(heading)
            n = seen.get(s, 0)
            seen[s] = n + 1
            out.add(s if n == 0 else f"{s}-{n}")
    return out


def _ignored(root):
    """The root-anchored patterns of .gitignore (build outputs: build/, out/, dist/, ...)."""
    try:
        with open(os.path.join(root, ".gitignore"), encoding="utf-8") as f:
            lines = [ln.strip() for ln in f]
    except OSError:
        return []
    return [ln.strip("/") for ln in lines if ln.startswith("/")]


def link_problems(page, root=ROOT):
    """One line per relative link of the page that does not resolve."""
    problems = []
    with open(os.path.join(root, page), encoding="utf-8") as f:
        text = _prose(f.read())
    text = CODE.sub("", text)  # a link inside `code` is not a link
    here = os.path.dirname(os.path.join(root, page))
    for target in LINK.findall(text):
        if re.match(r"^[a-z][a-z0-9+.-]*:", target, re.I):  # http:, https:, mailto:
            continue
        path, _, anchor = target.partition("#")
        full = os.path.normpath(os.path.join(here, path)) if path else os.path.join(root, page)
        if not os.path.exists(full):
            problems.append(f"{page}: link '{target}': no file {os.path.relpath(full, root)}")
        elif anchor and full.endswith(".md") and anchor not in anchors(full):
            problems.append(f"{page}: link '{target}': {os.path.relpath(full, root)} has no heading '#{anchor}'")
    return problems


def named_paths(page, root=ROOT):
    """The repository paths the page names in backticks: the ones whose first
    part is a top-level file or folder of the tree (not a build output), and
    the core's public headers as the code includes them (`oss/fit.h`)."""
    with open(os.path.join(root, page), encoding="utf-8") as f:
        text = _prose(f.read())
    ignored = _ignored(root)
    tops = {e for e in os.listdir(root) if not any(fnmatch.fnmatch(e, p) for p in ignored)}
    out = []
    for _, span in CODE.findall(text):
        span = span.strip()
        if "/" not in span or not PATHLIKE.match(span):
            continue
        first = span.split("/", 1)[0]
        if first == "oss" and span.endswith(".h"):
            out.append(os.path.join("core", "include", span))
        elif first in tops and not any(fnmatch.fnmatch(span.rstrip("/"), p) or fnmatch.fnmatch(span, p + "/*")
                                       for p in ignored):
            out.append(span)
    return out


def path_problems(page, root=ROOT):
    return [f"{page}: `{p}` does not exist" for p in named_paths(page, root)
            if not os.path.exists(os.path.join(root, p))]


@pytest.mark.parametrize("page", pages())
def test_every_relative_link_resolves(page):
    problems = link_problems(page)
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("page", pages())
def test_every_named_repository_path_exists(page):
    problems = path_problems(page)
    assert not problems, "\n".join(problems)


def test_the_docs_name_paths_at_all():
    # Guards the checker itself: a pattern that matched nothing would pass every page.
    named = [p for page in pages() for p in named_paths(page)]
    assert len(named) > 50 and len({p.split("/", 1)[0] for p in named}) >= 5, named


def test_a_missing_file_or_anchor_is_reported(tmp_path):
    # A tree of its own: a README with a good and a bad link, a good and a bad path.
    (tmp_path / "docs").mkdir()
    (tmp_path / "core").mkdir()
    (tmp_path / "core" / "a.h").write_text("", encoding="utf-8")
    (tmp_path / "docs" / "x.md").write_text("# The page\n\n## Its part: `code`, too\n", encoding="utf-8")
    (tmp_path / "README.md").write_text(
        "[x](docs/x.md) [part](docs/x.md#its-part-code-too) [y](docs/y.md) [bad](docs/x.md#nowhere)\n"
        "`core/a.h` `core/b.h` `build/bin/tool` [w](https://example.org/none)\n"
        "```\n[not a link](docs/z.md) `core/c.h`\n```\n", encoding="utf-8")
    (tmp_path / ".gitignore").write_text("/build/\n", encoding="utf-8")
    links = link_problems("README.md", str(tmp_path))
    assert links == ["README.md: link 'docs/y.md': no file docs/y.md",
                     "README.md: link 'docs/x.md#nowhere': docs/x.md has no heading '#nowhere'"]
    assert path_problems("README.md", str(tmp_path)) == ["README.md: `core/b.h` does not exist"]


def test_slugs_follow_githubs():
    assert slug("Fitting to the ground truth: `--fit` and `oss-fit`") == "fitting-to-the-ground-truth---fit-and-oss-fit"
    assert slug("Blender 3.4, 4.3 and 5.2") == "blender-34-43-and-52"
    assert slug("Half precision (mediump)") == "half-precision-mediump"
