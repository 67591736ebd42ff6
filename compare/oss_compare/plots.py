"""The report's matplotlib figures (Agg, PNG, through the core's writer:
oss_compare.files): the frame time per model, the labelled sheet of a frame, and
fidelity against cost per engine. bpy-free."""

import io

from . import files

ENGINE_NAMES = {"eevee": "EEVEE", "cycles": "Cycles"}


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save(fig, path, dpi):
    png = io.BytesIO()
    fig.savefig(png, format="png", dpi=dpi)
    _pyplot().close(fig)
    files.write(path, png.getvalue())


def frame_time(job, rows, path):
    """Render seconds against frame, one line per model and engine (timings.timing_rows)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for r in rows:
        frames, secs = zip(*r["series"])
        ax.plot(frames, secs, marker="o", label=f"{r['model']} ({r['engine']})")
    ax.set_xlabel("frame")
    ax.set_ylabel("render time (s)")
    ax.set_title(f"Frame time per model, {job.resolution[0]}x{job.resolution[1]}")
    ax.legend(fontsize=7)
    fig.tight_layout()
    _save(fig, path, 100)


def sheet(job, frame, tiles, path):
    """The frame's display images (tiles: (label, RGB)) side by side, four a row."""
    plt = _pyplot()
    cols = min(4, len(tiles))
    rows = (len(tiles) + cols - 1) // cols
    w, h = job.resolution
    fig, axes = plt.subplots(rows, cols, figsize=(cols * 3.2, rows * 3.2 * h / w + 0.3 * rows), squeeze=False)
    for ax in axes.flat:
        ax.axis("off")
    for ax, (label, rgb) in zip(axes.flat, tiles):
        ax.imshow(rgb)
        ax.set_title(label, fontsize=8)
    fig.suptitle(f"frame {frame}", fontsize=9)
    fig.tight_layout()
    _save(fig, path, 110)


def _marker(model):
    if model.startswith("principled"):
        return "^"
    return "s" if model.endswith("-fitted") else "o"


def _panel(ax, points, key, floor, ylabel):
    """One panel: a labelled point per model at (cost, points[key]), the
    noise floor's figure `floor` (None: none) as a horizontal line and
    Principled-SSS's cost (1) as a vertical one."""
    for p in points:
        y = p[key]
        if y is None:
            continue
        x = p["cost_vs_principled_sss"]
        ax.scatter([x], [y], marker=_marker(p["model"]), s=30, zorder=3)
        ax.annotate(p["model"], (x, y), textcoords="offset points", xytext=(4, 3), fontsize=7)
    if floor is not None:
        ax.axhline(floor, color="grey", linestyle="--", linewidth=1,
                   label="noise floor (ground truth halves)")
        ax.legend(fontsize=7, loc="best")
    ax.axvline(1.0, color="#bbbbbb", linestyle=":", linewidth=1)
    ax.set_xscale("log")
    _cost_ticks(ax, [p["cost_vs_principled_sss"] for p in points])
    ax.set_xlabel("mean frame time / Principled-SSS's (log scale)")
    ax.set_ylabel(ylabel)
    ax.grid(True, which="both", alpha=0.3)


def _cost_ticks(ax, costs):
    """Plain-number ticks at round ratios across the costs' range (the log
    axis of a range under a decade would otherwise show none)."""
    from matplotlib.ticker import FixedLocator, NullFormatter
    lo, hi = min(costs + [1.0]), max(costs + [1.0])
    ax.set_xlim(lo / 1.25, hi * 1.25)
    candidates = [0.1, 0.2, 0.3, 0.5, 0.7, 1.0, 1.5, 2.0, 3.0, 5.0, 7.0, 10.0, 20.0, 50.0, 100.0]
    ticks = [t for t in candidates if lo / 1.25 <= t <= hi * 1.25]
    ax.xaxis.set_major_locator(FixedLocator(ticks))
    ax.xaxis.set_major_formatter(lambda v, _: f"{v:g}x")
    ax.xaxis.set_minor_formatter(NullFormatter())


def fidelity_cost(job, engine, entry, path):
    """Two panels against cost (fidelity.for_engine's entry): object SSIM
    (higher is better) and object display RMSE (lower is better); the title
    names the scene, camera, engine and frames."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4))
    floor = entry["noise_floor"] or {}
    _panel(axes[0], entry["points"], "object_ssim", floor.get("ssim"), "object SSIM (higher is better)")
    _panel(axes[1], entry["points"], "object_rmse_display", floor.get("rmse_display"),
           "object display RMSE (lower is better)")
    frames = "held-out frames" if entry["frames"] == "held_out" else "all frames"
    fig.suptitle(f"Fidelity against cost: scene '{job.scene}', camera {job.camera}, "
                 f"{ENGINE_NAMES.get(engine, engine)}, object pixels, {frames}", fontsize=10)
    fig.tight_layout()
    _save(fig, path, 100)
