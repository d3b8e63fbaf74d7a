"""reach with the elastic rod: the inputs of the named cables (tensions or held pulls) whose
tip comes closest to a point, with the file's loads and friction.

A bounded least-squares search (scipy's trust-region reflective method) on the tip's distance,
each shape continued from the last by the warm solver (``Spec.solver``) and the tip's
derivative from the rod's KKT system (rod/tangent.py). With more cables than the three
coordinates of a point need, the inputs that reach the target are many; among them the one of
the smallest tension norm is found by SLSQP from the reached inputs. Both searches are local:
the answer is the best of a few starts, never certified as the global best. Inputs are never
below 0 (a cable cannot push) and never above the bound given.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..api.shape import Shape
from ..errors import InputError, SolverError

#: Distance below which a target counts as reached, mm.
REACHED_MM = 1e-7
#: Starts tried after the first when the target is not reached.
_MORE_STARTS = 3
#: ``follow``: Gauss-Newton steps at most, and the distance that ends them, mm.
_FOLLOW_STEPS = 12
_FOLLOW_MM = 1e-10


@dataclass(frozen=True)
class RodReach:
    """What reach with the rod found.

    Attributes
    ----------
    inputs : dict of str to float
        The named cables' inputs: N (``kind`` "tension") or given pulls, mm ("pull").
    kind : str
        "tension" or "pull".
    shape : Shape
        The rod's shape there.
    distance_mm : float
    jacobian : dict of str to numpy.ndarray, shape (3,)
        d tip / d input there, mm per N or mm per mm.
    tension_norm_N : float
        The Euclidean norm of every cable's tension there.
    least_norm : bool
        Whether the smallest tension norm among reaching inputs was searched for (more inputs than
        the target's three coordinates, and the target reached).
    at_bound : list of str
        The cables whose input is at its upper bound.
    evaluations : int
        Shapes solved.
    starts : int
        Starts of the local search.
    """

    inputs: dict
    kind: str
    shape: Shape
    distance_mm: float
    jacobian: dict
    tension_norm_N: float
    least_norm: bool
    at_bound: list
    evaluations: int
    starts: int
    scope: str = "local"


class InputSearch:
    """The tip, tensions and their derivatives at the named cables' inputs, from one warm solver
    (each shape continued from the last), and a local bounded search for a target.

    Parameters
    ----------
    spec : api.Spec
    names : list of str
        The cables that act.
    kind : str
        "tension" or "pull" (the kinematic model: "pull").
    model : str, optional
        "mechanics" or "kinematic".
    elements : int, optional
    settings : rod.RodSettings, optional
    weight_mm : float, optional
        Targets are poses (tip and normal), the normal's miss weighed by this, mm per unit.
    """

    def __init__(
        self, spec, names, kind, model: str = "mechanics", elements=None, settings=None, weight_mm=None
    ) -> None:
        self.solver = spec.solver(model=model, elements=elements, settings=settings)
        self.weight_mm = weight_mm
        self.names, self.kind = list(names), kind
        self.count = 0
        self._key: tuple | None = None

    def at(self, x) -> Shape:
        """The shape at inputs x (N or mm, in the order of ``names``).

        Parameters
        ----------
        x : array_like, shape (m,)

        Returns
        -------
        Shape
        """
        key = tuple(float(v) for v in x)
        if key != self._key:
            values = dict(zip(self.names, key, strict=True))
            self._key = None  # until solved
            self.solver.step(**({"tensions": values} if self.kind == "tension" else {"pulls": values}))
            self._key = key
            self.count += 1
        assert self.solver.shape is not None
        return self.solver.shape

    def tip_jacobian(self, x, estimate: bool = False) -> np.ndarray:
        """d tip / d inputs at x.

        Parameters
        ----------
        x : array_like, shape (m,)
        estimate : bool, optional
            The warm solver's slope from its factored Jacobian (``WarmSolver.jacobian``).

        Returns
        -------
        numpy.ndarray, shape (3, m)
            mm per N or per mm.
        """
        self.at(x)
        jac = self.solver.jacobian(estimate=estimate)
        return np.stack([jac[n] for n in self.names], axis=1)

    def tensions(self, x) -> np.ndarray:
        """Every cable's tension at x.

        Parameters
        ----------
        x : array_like, shape (m,)

        Returns
        -------
        numpy.ndarray, shape (C,)
            N.
        """
        shape = self.at(x)
        return np.array([float(shape.cables[c.name].tension or 0.0) for c in self.solver.cables])

    def tension_jacobian(self, x) -> np.ndarray:
        """d tensions / d inputs at x (rod model).

        Parameters
        ----------
        x : array_like, shape (m,)

        Returns
        -------
        numpy.ndarray, shape (C, m)
            N per N or per mm.
        """
        self.at(x)
        jac = self.solver.tension_jacobian()
        return np.stack([jac[n] for n in self.names], axis=1)

    def residual(self, x, target) -> np.ndarray:
        """The shape's miss of a target at x: tip - target (3,), or with a pose (6,) the tip's
        miss and W (n - n_target), n the tip normal and W ``weight_mm`` (as ``Target`` weighs it).

        Parameters
        ----------
        x : array_like, shape (m,)
        target : numpy.ndarray, shape (3,) or (6,)
            The tip point, mm, then (a pose) W times the unit normal.

        Returns
        -------
        numpy.ndarray, shape like target
            mm.
        """
        shape = self.at(x)
        if len(target) == 3:
            return shape.tip - target
        return np.concatenate([shape.tip - target[:3], self.weight_mm * shape.normals[-1] - target[3:]])

    def target_jacobian(self, x, estimate: bool = False) -> np.ndarray:
        """d residual / d inputs at x: the tip's Jacobian, with a pose (``weight_mm`` set) the
        weighted normal's under it.

        Parameters
        ----------
        x : array_like, shape (m,)
        estimate : bool, optional
            As in ``tip_jacobian``.

        Returns
        -------
        numpy.ndarray, shape (3, m) or (6, m)
        """
        tip = self.tip_jacobian(x, estimate)
        if self.weight_mm is None:
            return tip
        jac = self.solver.normal_jacobian(estimate=estimate)
        normal = np.stack([jac[n] for n in self.names], axis=1)
        return np.vstack([tip, self.weight_mm * normal])

    def follow(self, x0, target, high, tol_mm: float) -> tuple[float, np.ndarray]:
        """A Gauss-Newton search on the inputs from x0, near the target (a path's next waypoint),
        with the bounded least squares of ``local`` where it does not come within ``tol_mm``.

        The slope is the warm solver's tangent at x0 (no Jacobian built) updated by Broyden's
        rank-one secant after each step, so that a waypoint costs a few warm steps; a step is
        clipped to the bounds. It stops at _FOLLOW_MM or where a step no longer halves the
        distance (the rounding floor, a bound, an unreachable waypoint).

        Parameters
        ----------
        x0 : array_like, shape (m,)
        target : numpy.ndarray, shape (3,) or (6,)
            As ``residual`` takes it.
        high : numpy.ndarray, shape (m,)
        tol_mm : float
            The distance that needs no bounded search.

        Returns
        -------
        distance : float
            mm.
        x : numpy.ndarray, shape (m,)
        """
        from ..errors import UnreachablePullError
        from ..kinematic.cables import ConflictingPullsError

        x = np.clip(np.asarray(x0, float), 0.0, high)
        best: tuple[float, np.ndarray] = (math.inf, x)
        try:
            r = self.residual(x, target)
            slope = self.target_jacobian(x, estimate=True)
            for _ in range(_FOLLOW_STEPS):
                distance = float(np.linalg.norm(r))
                if distance >= 0.5 * best[0]:
                    break
                best = (distance, x)
                if distance <= _FOLLOW_MM:
                    break
                new = np.clip(x - np.linalg.lstsq(slope, r, rcond=None)[0], 0.0, high)
                dx = new - x
                if not dx.any():
                    break
                r_new = self.residual(new, target)
                slope = slope + np.outer(r_new - r - slope @ dx, dx) / float(dx @ dx)
                x, r = new, r_new
            distance = float(np.linalg.norm(r))
            if distance < best[0]:
                best = (distance, x)
        except (SolverError, ConflictingPullsError, UnreachablePullError):  # inputs no shape takes
            pass
        if best[0] <= tol_mm:
            self.at(best[1])
            return best
        return self.local(best[1] if math.isfinite(best[0]) else x0, target, high)

    def local(self, x0, target, high) -> tuple[float, np.ndarray]:
        """A bounded least-squares search of the tip's distance to ``target`` from x0.

        Parameters
        ----------
        x0 : array_like, shape (m,)
        target : numpy.ndarray, shape (3,) or (6,)
            As ``residual`` takes it.
        high : numpy.ndarray, shape (m,)
            Upper bounds (inf: none); the lower bound is 0.

        Returns
        -------
        distance : float
            mm.
        x : numpy.ndarray, shape (m,)
        """
        from scipy.optimize import least_squares

        from ..errors import UnreachablePullError
        from ..kinematic.cables import ConflictingPullsError

        best: list = [math.inf, np.clip(np.asarray(x0, float), 0.0, high)]

        def residual(x):
            r = self.residual(x, target)
            if float(np.linalg.norm(r)) < best[0]:
                best[:] = [float(np.linalg.norm(r)), np.array(x, float)]
            return r

        try:
            least_squares(
                residual, best[1], jac=self.target_jacobian, bounds=(np.zeros(len(best[1])), high),
                xtol=1e-15, ftol=1e-15, gtol=1e-15,
            )  # fmt: skip
        except (SolverError, ConflictingPullsError, UnreachablePullError):  # inputs no shape takes: the best before
            if not math.isfinite(best[0]):
                raise
        self.at(best[1])
        return best[0], best[1]

    def from_starts(self, target, high, reached_mm: float = REACHED_MM) -> tuple[float, np.ndarray, int]:
        """The best of local searches from the unloaded robot and, when that does not reach the
        target, from each of a few cables alone at the input its first-order step asks for.

        Parameters
        ----------
        target : numpy.ndarray, shape (3,) or (6,)
            As ``residual`` takes it.
        high : numpy.ndarray, shape (m,)
        reached_mm : float, optional
            A start that comes this close ends the search.

        Returns
        -------
        distance : float
        x : numpy.ndarray, shape (m,)
        starts : int
            The starts tried.

        Raises
        ------
        SolverError
            No start solves.
        """
        m = len(self.names)
        best = None
        starts = [np.zeros(m)]
        tried = 0
        while starts:
            x0 = starts.pop(0)
            tried += 1
            try:
                found = self.local(x0, target, high)
            except SolverError:
                continue
            if best is None or found[0] < best[0]:
                best = found
            if best[0] <= reached_mm:
                break
            if tried == 1:  # one cable at a time, at the input its first-order step says
                j0 = self.target_jacobian(np.zeros(m))
                gap = float(np.linalg.norm(self.residual(np.zeros(m), target)))
                for k in np.argsort(-np.linalg.norm(j0, axis=0))[:_MORE_STARTS]:
                    x = np.zeros(m)
                    x[k] = min(gap / max(float(np.linalg.norm(j0[:, k])), 1e-12), 0.9 * high[k])
                    starts.append(x)
        if best is None:
            raise SolverError("the model has no shape at any start of the search")
        self.at(best[1])
        return best[0], best[1], tried


def reach_rod(
    spec,
    names: list[str],
    tip,
    kind: str = "tension",
    upper: float | None = None,
    elements: int | None = None,
    settings=None,
) -> RodReach:
    """The inputs of the named cables (the others free) whose rod tip comes closest to a point.

    Parameters
    ----------
    spec : api.Spec
        With its loads and friction.
    names : list of str
        The cables that act.
    tip : array_like, shape (3,)
        Target tip point, mm.
    kind : str, optional
        "tension" (each named cable pulled with a tension, N) or "pull" (held at a pull, mm).
    upper : float, optional
        The inputs' upper bound (N or mm; default none). The lower bound is 0.
    elements : int, optional
        The rod's elements per segment.
    settings : rod.RodSettings, optional

    Returns
    -------
    RodReach

    Raises
    ------
    InputError
        No names, an unknown or repeated name, a bad kind or bound.
    SolverError
        The rod has no equilibrium at the first start.
    """

    known = spec.names
    if not names:
        raise InputError("name the cables that act", field="names")
    for name in names:
        if name not in known:
            raise InputError(f"no cable named {name!r} (cables: {', '.join(known)})", field="names")
    if len(set(names)) != len(names):
        raise InputError("give distinct cables", field="names")
    if kind not in ("tension", "pull"):
        raise InputError(f"{kind!r} is not an input (tension or pull)", field="inputs")
    if upper is not None and not (np.isfinite(upper) and upper > 0):
        raise InputError(f"{upper} is not a bound above 0", field="max")
    target = np.asarray(tip, dtype=float)
    m = len(names)
    high = np.full(m, np.inf if upper is None else float(upper))
    ev = InputSearch(spec, names, kind, "mechanics", elements, settings)
    distance, x, tried = ev.from_starts(target, high)
    best = (distance, x)
    x = best[1]
    least = bool(m > 3 and best[0] <= REACHED_MM)
    if least:
        x = _least_norm(ev, x, target, high)
    shape = ev.at(x)
    distance = float(np.linalg.norm(shape.tip - target))
    inputs = dict(zip(names, map(float, x), strict=True))
    return RodReach(
        inputs=inputs,
        kind=kind,
        shape=shape,
        distance_mm=distance,
        jacobian=ev.solver.jacobian(),
        tension_norm_N=float(np.linalg.norm(ev.tensions(x))),
        least_norm=least,
        at_bound=[n for n, v in inputs.items() if upper is not None and v >= upper * (1 - 1e-9)],
        evaluations=ev.count,
        starts=tried,
    )


def _least_norm(ev: InputSearch, x0, target, high):
    """The inputs of the smallest tension norm that keep the tip on the target, from reaching
    inputs x0 (SLSQP); x0 again when it does not end on the target."""
    from scipy.optimize import minimize

    bounds = [(0.0, None if not np.isfinite(h) else float(h)) for h in high]
    result = minimize(
        lambda x: float(np.sum(ev.tensions(x) ** 2)),
        x0,
        jac=lambda x: 2.0 * ev.tension_jacobian(x).T @ ev.tensions(x),
        bounds=bounds,
        constraints=[{"type": "eq", "fun": lambda x: ev.at(x).tip - target, "jac": ev.tip_jacobian}],
        method="SLSQP",
        options={"ftol": 1e-16, "maxiter": 200},
    )
    x = np.clip(result.x, 0.0, high)
    if np.linalg.norm(ev.at(x).tip - target) > REACHED_MM:
        from scipy.optimize import least_squares

        fit = least_squares(  # back onto the target from the smaller-norm inputs
            lambda y: ev.at(y).tip - target, x, jac=ev.tip_jacobian, bounds=(np.zeros(len(x)), high), xtol=1e-14
        )
        x = fit.x if np.linalg.norm(ev.at(fit.x).tip - target) <= REACHED_MM else x0
    ev.at(x)
    return x
