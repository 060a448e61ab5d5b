"""analyze() against the straightforward reference implementation (tests/bench/naive.py)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from kinematics import analyze
from tests.bench.naive import naive_analyze
from tests.rigid import random_rigid_motion


def same(x, y, scale: float) -> None:
    if x is None or y is None:
        assert x is None and y is None
    else:
        np.testing.assert_allclose(x, y, rtol=1e-9, atol=1e-12 * scale)


@settings(max_examples=150, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(3, 7),
       noise=st.sampled_from([0.0, 1e-6, 1e-2, 1.0]), with_acc=st.booleans())
def test_analyze_agrees_with_the_reference_implementation(seed, n, noise, with_acc) -> None:
    m = random_rigid_motion(seed, n, 1.0)
    rng = np.random.default_rng(seed)
    v = m.velocities + noise * rng.normal(size=m.velocities.shape)
    acc = m.accelerations + noise * rng.normal(size=m.velocities.shape) if with_acc else None
    ours, ref = analyze(m.points, v, acc), naive_analyze(m.points, v, acc)
    scale = float(np.abs(v).max() + np.abs(m.omega).max())
    assert ours.collinear == ref.collinear and ours.omega_zero == ref.omega_zero
    same(ours.omega, ref.omega, scale)
    assert ours.velocity.compatible == ref.velocity.compatible
    same(ours.velocity.residual, ref.velocity.residual, 1.0)
    same(ours.velocity.round_off_floor, ref.velocity.round_off_floor, 1.0)
    same([pc.difference for pc in ours.velocity.pairs],
         [pc.difference for pc in ref.velocity.pairs], scale)
    same([pc.round_off_floor for pc in ours.velocity.pairs],
         [pc.round_off_floor for pc in ref.velocity.pairs], 1.0)
    assert [pc[:2] for pc in ours.velocity.mismatched_pairs] == \
        [pc[:2] for pc in ref.velocity.mismatched_pairs]
    same(ours.screw_axis.point, ref.screw_axis.point, 1.0)
    same(ours.screw_axis.pitch, ref.screw_axis.pitch, 1.0)
    if n == 3:
        assert ours.trace_form.singular == ref.trace_form.singular
        assert ours.trace_form.rcond <= 3 * ref.trace_form.rcond + 1e-15
        assert ours.trace_form.rcond >= ref.trace_form.rcond - 1e-15
        if not ours.trace_form.singular and ours.trace_form.rcond > 1e-6:
            same(ours.trace_form.omega, ref.trace_form.omega, scale / ours.trace_form.rcond)
    if with_acc:
        same(ours.omega_dot, ref.omega_dot, scale**2)
        assert ours.acceleration.compatible == ref.acceleration.compatible
        same(ours.acceleration.residual, ref.acceleration.residual, 1.0)
        same(ours.acceleration.round_off_floor, ref.acceleration.round_off_floor, 1.0)
        same([pc.difference for pc in ours.acceleration.pairs],
             [pc.difference for pc in ref.acceleration.pairs], scale**2)
        same([pc.required for pc in ours.acceleration.pairs],
             [pc.required for pc in ref.acceleration.pairs], scale**2)
        assert [pc[:2] for pc in ours.acceleration.mismatched_pairs] == \
            [pc[:2] for pc in ref.acceleration.mismatched_pairs]
