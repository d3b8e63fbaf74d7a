"""The one-cable solver's closed-form KKT steps are the solutions of the 4 x 4 systems that a
general solver (LAPACK, numpy.linalg) gives, and its determinant is the matrix's."""

from __future__ import annotations

import numpy as np

from cablebot.kinematic.segment import kkt_determinant, kkt_steps


def systems(rng, n):
    h = rng.normal(size=(n, 3, 3))
    h = h + h.transpose(0, 2, 1)
    g = rng.normal(size=(n, 3))
    return h, g


def entries(h):
    return tuple(h[:, i, j] for i, j in ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)))


def bordered(h, g):
    m = np.zeros((len(h), 4, 4))
    m[:, :3, :3], m[:, :3, 3], m[:, 3, :3] = h, g, g
    return m


def test_the_closed_form_steps_solve_the_kkt_systems():
    rng = np.random.default_rng(11)
    h, g = systems(rng, 500)
    h[:50, 2, :] = h[:50, :, 2] = 0.0  # a singular H (a free direction) with a regular M
    h[:50, 2, 2] = 0.0
    res = rng.normal(size=(500, 4))
    m = bordered(h, g)
    want = np.linalg.solve(m, -res[..., None])[..., 0]
    got = np.stack(kkt_steps(entries(h), tuple(g.T), tuple(res[:, :3].T), res[:, 3]), axis=1)
    scale = np.abs(want).max(axis=1, keepdims=True) * np.linalg.cond(m)[:, None]
    assert (np.abs(got - want) <= 1e-14 * scale).all()
    assert np.allclose(kkt_determinant(entries(h), tuple(g.T)), np.linalg.det(m), rtol=1e-12, atol=1e-12)


def test_a_singular_kkt_system_gives_a_non_finite_step():
    rng = np.random.default_rng(12)
    h, g = systems(rng, 3)
    g[:] = 0.0  # no constraint gradient: M is singular
    with np.errstate(all="ignore"):
        steps = kkt_steps(entries(h), tuple(g.T), (np.ones(3),) * 3, np.ones(3))
    assert not np.isfinite(np.stack(steps)).any()
