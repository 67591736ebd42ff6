"""The progress line of an oss-compare run, one per finished image:

    [done/total] what finished  (elapsed 412 s, ~1630 s left)

The time left weighs each image by its kind, because the kinds cost very
different times: a ground truth (Cycles path tracing at its own samples) is
about 16 model frames, a capture of the fit's data about 2 (measured in
make demo's timings.jsonl on the bunny, 2026-12-24: ground truth 106 s, a
capture 12 s, an EEVEE model frame 6.7 s). An average over all images
finished so far therefore says too little after the first ground truth and
far too much after the first model frames.

A kind's cost is the mean render seconds of its images finished in this run
(the worker's OSS_IMAGE seconds), or, before one has finished, its PRIOR
weight times the measured kinds' seconds per weight. The time left is the
elapsed wall time times the remaining images' cost over the finished ones':
Blender's start, the scene's build and parallel workers scale alike. bpy-free.
"""

import collections
import time

# The cost of one image of each kind, relative to a model's EEVEE frame
# (the measurement above; a Cycles model frame renders at the models' few
# samples, about 2).
PRIOR = {"groundtruth": 16.0, "capture": 2.0, "cycles": 2.0, "eevee": 1.0}


def kind(engine, model):
    """The cost class of an image: 'groundtruth', 'capture' or its engine."""
    if model in ("groundtruth", "capture"):
        return model
    return engine if engine in PRIOR else "eevee"


class Progress:
    """`total` images, `done` of them complete before this run; `pending`
    the (engine, model) of each image still to render (its kind weighs the
    time left). `clock` is time.monotonic (a test passes its own)."""

    def __init__(self, total, done, pending=(), clock=time.monotonic):
        self.total, self.done, self.clock = total, done, clock
        self.start = clock()
        self.rendered = 0
        self.pending = collections.Counter(kind(*k) for k in pending)
        self.finished = collections.Counter()
        self.timed = collections.Counter()
        self.seconds = collections.Counter()

    def add(self, pending):
        """More images to render in this run (a fit's step back renders
        images a second time)."""
        pending = list(pending)
        self.total += len(pending)
        self.pending.update(kind(*k) for k in pending)

    def expect(self, pending):
        """Exactly `pending` is left to render (after a fit, which removes
        the fitted images of an earlier one)."""
        pending = list(pending)
        self.pending = collections.Counter(kind(*k) for k in pending)
        self.done = self.total - len(pending)

    def _cost(self):
        per_weight = [self.seconds[k] / self.timed[k] / PRIOR[k] for k in self.timed if self.timed[k]]
        scale = sum(per_weight) / len(per_weight) if per_weight else 1.0
        return {k: self.seconds[k] / self.timed[k] if self.timed[k] else PRIOR[k] * scale for k in PRIOR}

    def left(self):
        """Seconds left, or None before the first image of this run."""
        if not self.rendered:
            return None
        elapsed = self.clock() - self.start
        cost = self._cost()
        spent = sum(n * cost[k] for k, n in self.finished.items())
        if spent <= 0.0:  # only images of no kind: the plain average
            return elapsed / self.rendered * (self.total - self.done)
        return elapsed * sum(n * cost[k] for k, n in self.pending.items() if n > 0) / spent

    def eta(self):
        """'~N s left', or 'time left unknown' before the first image."""
        left = self.left()
        return "time left unknown" if left is None else f"~{left:.0f} s left"

    def line(self, msg, image=None, seconds=None):
        """Prints the line of one finished (or failed) image; `image` its
        (engine, model), `seconds` its render time when it rendered."""
        self.done += 1
        self.rendered += 1
        if image is not None:
            k = kind(*image)
            if self.pending[k] > 0:
                self.pending[k] -= 1
            self.finished[k] += 1
            if seconds is not None and seconds >= 0.0:
                self.timed[k] += 1
                self.seconds[k] += float(seconds)
        elapsed = self.clock() - self.start
        print(f"[{self.done}/{self.total}] {msg}  (elapsed {elapsed:.0f} s, {self.eta()})", flush=True)
