"""make docs-images' sheet (oss_compare.docs), from stand-in tiles, and the
documentation's layout: a short README, the pictures shown by docs/ (no Blender)."""

import os
import re

import numpy as np
import pytest

from oss_compare import docs


def test_the_sheet_has_the_four_tiles_at_their_size_in_order(tmp_path):
    out = tmp_path / "cmp"
    (out / "png").mkdir(parents=True)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    tiles = docs.tile_paths(str(out), "eevee", 61)
    assert [os.path.basename(p) for _, p in tiles] == ["oss_eevee_0061.png", "oss-exact_eevee_0061.png",
                                                       "principled-sss_eevee_0061.png", "groundtruth_cycles_0061.png"]
    assert [label for label, _ in tiles] == ["OSS, scene-lit (EEVEE)", "OSS exact, the paper's form (EEVEE)",
                                             "Principled BSDF + subsurface (EEVEE)",
                                             "ground truth (Cycles path tracing)"]
    colours = [(1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 0)]
    for (_, path), c in zip(tiles, colours):
        plt.imsave(path, np.tile(np.array(c, dtype=float), (27, 48, 1)))
    sheet = str(tmp_path / "docs" / "sheet.png")
    docs.write_sheet(tiles, "caption", sheet)
    img = plt.imread(sheet)
    gap = 4
    assert img.shape[1] == 4 * 48 + 3 * gap  # each tile at its pixel size
    row = img[img.shape[0] // 2 + 5]
    for i, c in enumerate(colours):
        assert np.allclose(row[i * (48 + gap) + 24, :3], c, atol=0.02)
    assert not [f for f in os.listdir(tmp_path / "docs") if ".tmp" in f]


def test_a_missing_tile_is_an_error(tmp_path):
    with pytest.raises(FileNotFoundError):
        docs.write_sheet(docs.tile_paths(str(tmp_path), "eevee", 61), "caption", str(tmp_path / "sheet.png"))


# The layout of the documentation (issue 24): a short README whose first
# screen has the picture, the install and the two commands, and the rest in
# docs/, where every picture that make docs-images, make demo and
# make screenshots write is shown by a page.
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
IMAGE = re.compile(r"!\[[^\]]*\]\(\s*([^)\s]+)\s*\)")


def _read(rel):
    with open(os.path.join(ROOT, rel), encoding="utf-8") as f:
        return f.read()


def _pages():
    return ["README.md"] + [os.path.join("docs", f) for f in sorted(os.listdir(os.path.join(ROOT, "docs")))
                            if f.endswith(".md")]


def test_the_readme_is_short_and_its_first_screen_has_the_essentials():
    lines = _read("README.md").splitlines()
    assert len(lines) <= 150, f"README.md has {len(lines)} lines; move the rest into docs/"
    first = "\n".join(lines[:70])
    for needed in ("make addon", "make demo", "make test", "](docs/"):
        assert needed in first, f"README.md's first screen lacks {needed!r}"
    pictures = IMAGE.findall("\n".join(lines))
    assert len(pictures) == 1 and pictures[0].startswith("docs/") and IMAGE.search(first), pictures


def test_every_picture_in_docs_is_shown_by_a_page():
    shown = set()
    for page in _pages():
        here = os.path.dirname(page)
        shown |= {os.path.normpath(os.path.join(here, p)) for p in IMAGE.findall(_read(page))}
    pictures = {os.path.join("docs", f) for f in os.listdir(os.path.join(ROOT, "docs")) if f.endswith(".png")}
    assert os.path.join("docs", "scene_lit_character.png") in shown  # this sheet, make docs-images'
    assert not pictures - shown, f"pictures no page shows: {sorted(pictures - shown)}"


def test_glsl_md_sends_many_materials_to_library_and_names_the_snippet_guards():
    """docs/glsl.md (issue 25, class 7): its --name row says --library is the
    way for many materials (it said 'several materials can share one
    shader'), and 'Snippets in one shader' names each guard the generator
    writes at the top of a snippet (oss.generate_glsl, named and unnamed)."""
    import oss
    text = _read(os.path.join("docs", "glsl.md"))
    row = next(line for line in text.splitlines() if line.startswith("| `--name NAME` |"))
    assert "`--library`" in row and "several materials can share one shader" not in row, row
    section = text.split("### Snippets in one shader\n", 1)[1].split("\n## ", 1)[0]
    for name, own in (("", "OSS_SNIPPET_UNNAMED"), ("a", "OSS_SNIPPET_a")):
        frag = oss.generate_glsl("oss", oss.Material("skin1"), snippet=True, name=name)["fragment"]
        assert re.findall(r"^#define (OSS_SNIPPET_\w+)", frag, re.M) == ["OSS_SNIPPET_SHARED", own]
        assert len(re.findall(r"^#error ", frag, re.M)) == 2
    for needed in ("`OSS_SNIPPET_SHARED`", "`OSS_SNIPPET_<id>`", "`OSS_SNIPPET_UNNAMED`", "`#error`", "`--library`",
                   "target", "precision", "lighting"):
        assert needed in section, needed
