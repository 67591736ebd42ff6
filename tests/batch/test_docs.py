"""make docs-images' sheet (oss_compare.docs), from stand-in tiles: no Blender."""

import os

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
                                             "Principled BSDF + subsurface (EEVEE)", "ground truth (Cycles path tracing)"]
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
