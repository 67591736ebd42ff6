"""Batch evaluation: the C++ core (through the `oss` module) against a
straightforward numpy implementation of the same formulas (numpy_models.py),
timed in one process on the same inputs, one core each. Prints the ratio
numpy time / C++ time per model; the target is at least 10x for every model
(issue 22; the core's batch loops are structure-of-arrays blocks with the
exponentials through glibc's libmvec, core/src/models/vector_exp.h). The C++ and
the numpy repetitions alternate and each keeps its best: the project's
virtual machine runs at speeds that differ by up to 2.5x for seconds at a
time, which a block of C++ runs followed by a block of numpy runs would
read as a ratio.

    PYTHONPATH=build/plugin /usr/bin/python3 bench/compare_numpy.py [--n N] [--repeat R]
"""

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import numpy_models  # noqa: E402

import oss  # noqa: E402

TARGET = 10.0


def best_times(fns, repeat):
    """The best wall time of each function over `repeat` rounds, the
    functions called in turn within each round."""
    best = [float("inf")] * len(fns)
    for _ in range(repeat):
        for k, fn in enumerate(fns):
            t0 = time.perf_counter()
            fn()
            best[k] = min(best[k], time.perf_counter() - t0)
    return best


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=1_000_000, help="shading points per batch (default 1e6)")
    ap.add_argument("--repeat", type=int, default=9, help="timed rounds; the best is kept (default 9)")
    ap.add_argument("--preset", default="skin1")
    args = ap.parse_args(argv)
    if args.n < 1 or args.repeat < 1:
        ap.error("--n and --repeat must be >= 1")

    rng = np.random.default_rng(1)
    def unit(n):
        v = rng.normal(size=(n, 3))
        return v / np.linalg.norm(v, axis=1, keepdims=True)
    P = unit(args.n)
    N, T, V = P.copy(), unit(args.n), unit(args.n)
    light, color, L = np.array([0.5, 1.5, 2.0]), (1.0, 1.0, 1.0), 2.0
    material = oss.Material(args.preset)

    print(f"batch of {args.n} shading points, preset {args.preset}, best of {args.repeat}")
    print(f"{'model':8s} {'C++ ms':>9s} {'numpy ms':>9s} {'ratio':>7s}  max rel diff")
    worst = float("inf")
    for name in oss.MODELS:
        model = oss.make_model(name, material)
        cpp = model.radiance(P, N, T, V, light, color, L)
        ref = numpy_models.MODELS[name](material, P, N, T, V, light, color, L)
        diff = float(np.max(np.abs(cpp - ref) / np.maximum(np.abs(ref), 1e-300)))
        t_cpp, t_np = best_times([lambda: model.radiance(P, N, T, V, light, color, L),
                                  lambda: numpy_models.MODELS[name](material, P, N, T, V, light, color, L)],
                                 args.repeat)
        ratio = t_np / t_cpp
        worst = min(worst, ratio)
        print(f"{name:8s} {t_cpp * 1e3:9.2f} {t_np * 1e3:9.2f} {ratio:6.1f}x  {diff:.1e}")
    verdict = "meets" if worst >= TARGET else "misses"
    print(f"slowest ratio {worst:.1f}x: {verdict} the {TARGET:.0f}x target")
    return 0


if __name__ == "__main__":
    sys.exit(main())
