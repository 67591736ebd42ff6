"""The progress line's time left (oss_compare.progress) weighs each image
by its kind: after the first ground truth of a run whose ground truths cost
many model frames, the estimate is within 30% of the time really left
(issue 24, step 6), where the plain average of the images so far is not.
A clock of our own drives it: no render, no sleep."""

import pytest

from oss_compare.progress import PRIOR, Progress, kind


class Clock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def run(order, seconds, overhead=0.0):
    """Renders `order` ([(engine, model)]) one after another, each taking
    seconds[kind] plus `overhead` of wall time; yields (progress, the real
    time left) after each image."""
    clock = Clock()
    p = Progress(len(order), 0, order, clock=clock)
    wall = [seconds[kind(*k)] + overhead for k in order]
    for i, k in enumerate(order):
        clock.now += wall[i]
        p.line(f"image {i}", k, seconds[kind(*k)])
        yield p, sum(wall[i + 1:])


# make demo's bunny, as its timings.jsonl measured it (seconds per image):
# 6 ground truths, 6 captures, 72 EEVEE model frames.
DEMO = {"groundtruth": 106.3, "capture": 12.0, "eevee": 6.7, "cycles": 13.0}
ORDER = ([("cycles", "groundtruth")] * 6 + [("cycles", "capture")] * 6 + [("eevee", "oss")] * 72)


def test_after_the_first_ground_truth_the_time_left_is_within_30_percent():
    p, real = next(run(ORDER, DEMO, overhead=1.5))
    assert p.done == 1
    assert abs(p.left() - real) <= 0.3 * real, (p.left(), real)


def test_the_plain_average_would_not_be():
    # What the estimate was before: the mean over the images so far.
    p, real = next(run(ORDER, DEMO, overhead=1.5))
    plain = (p.clock() - p.start) / p.rendered * (p.total - p.done)
    assert abs(plain - real) > 0.3 * real


def test_the_estimate_stays_within_30_percent_once_every_kind_is_seen():
    for p, real in run(ORDER, DEMO, overhead=1.5):
        if p.done >= 13 and real > 60:
            assert abs(p.left() - real) <= 0.3 * real, (p.done, p.left(), real)


def test_models_first_then_ground_truths():
    # The other order (an EEVEE chunk finishing first): the prior weighs the
    # ground truths still to come.
    order = [("eevee", "oss")] * 20 + [("cycles", "groundtruth")] * 4
    p, real = next(run(order, DEMO))
    assert abs(p.left() - real) <= 0.3 * real, (p.left(), real)


def test_added_and_expected_images_count():
    clock = Clock()
    p = Progress(3, 1, [("eevee", "oss")] * 2, clock=clock)
    clock.now = 10.0
    p.line("one", ("eevee", "oss"), 10.0)
    assert (p.done, p.total) == (2, 3) and p.left() == pytest.approx(10.0)
    p.add([("eevee", "oss-fitted")] * 2)  # a step back renders two again
    assert p.total == 5 and p.left() == pytest.approx(30.0)
    p.expect([("eevee", "oss-fitted")])
    assert p.done == 4 and p.left() == pytest.approx(10.0)


def test_before_any_image_the_time_left_is_unknown():
    p = Progress(4, 0, [("eevee", "oss")] * 4, clock=Clock())
    assert p.left() is None and p.eta() == "time left unknown"


def test_a_failed_image_counts_without_a_time():
    clock = Clock()
    p = Progress(3, 0, [("eevee", "oss")] * 3, clock=clock)
    clock.now = 5.0
    p.line("FAILED", ("eevee", "oss"))
    assert p.done == 1 and p.left() == pytest.approx(10.0)


def test_every_kind_has_a_prior():
    assert {kind("cycles", "groundtruth"), kind("cycles", "capture"), kind("cycles", "oss"),
            kind("eevee", "principled-sss"), kind("workbench", "oss")} <= set(PRIOR)
