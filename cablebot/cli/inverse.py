"""The inverse commands: reach (the pull for a target) and design (the routing and pull)."""

from __future__ import annotations

import time
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

from ..errors import InputError, SolverError
from . import figures
from .common import (
    Model,
    app,
    check_scheduler,
    clean_errors,
    elements_option,
    err,
    json_option,
    load,
    model_option,
    number,
    positive_int,
    progress,
    routing_argument,
    run_json,
    scheduler_option,
    stdout_option,
    strict_float,
    tip_option,
    workers_option,
)
from .figures import refuse_unused
from .limits import check_point
from .rod import friction_option, max_iterations_option, needs_mechanics, rod_settings, with_friction


class Inputs(StrEnum):
    tension = "tension"
    pull = "pull"


inputs_option = click.option(
    "--inputs",
    type=click.Choice(Inputs),
    help="Mechanics model: what is solved for, each named cable's tension (default) or held pull.",
)

#: reach and track: the bounds on what is solved for.
max_tension_option = click.option(
    "--max-tension", metavar="N", type=strict_float, help="Mechanics model: the largest tension of a cable, N."
)
max_pull_option = click.option(
    "--max-pull", metavar="MM", type=strict_float, help="With --inputs pull: the largest pull of a cable, mm."
)

if TYPE_CHECKING:
    from ..inverse.design import Candidate
    from ..inverse.rerank import RodCandidate

#: The files design writes into its folder (the set replaced as a whole).
DESIGN_FILES = ("design_*.yaml", "run.json")

normal_option = click.option(
    "--normal",
    metavar="NX NY NZ",
    nargs=3,
    type=strict_float,
    help="Target tip disk normal (any length); the error adds W times the normal's mismatch.",
)
weight_option = click.option(
    "--weight",
    metavar="W",
    type=strict_float,
    default=10.0,
    help="With --normal: mm of error per unit of normal mismatch |n - n_target| (about mm per rad).",
)


def _target(tip, normal, weight, profile=None):
    from ..inverse.reach import Target

    refuse_unused(weight=None if normal is not None else "--normal")  # the weight of the normal's error

    if profile is not None:
        if normal is not None:
            raise InputError("--normal goes with --tip, not with --target", field="option --normal")
        return Target(profile_mm=profile)
    return Target(
        tip_mm=check_point(tip),
        normal=None if normal is None else check_point(normal, "option --normal"),
        weight_mm=weight,
    )


def _parse_names(text: str | None) -> list[str] | None:
    if text is None:
        return None
    names = [t.strip() for t in text.split(",")]
    if not all(names):
        raise InputError(f"{text!r} has an empty cable name (write the cables like A,B)", field="option --cables")
    return names


def _acting(spec, kind: str, max_tension, max_pull, cables: str | None) -> tuple[float | None, list[str]]:
    """The bound of the inputs solved for (``kind`` "tension" or "pull") and the cables that act:
    reach's and track's one reading of --max-tension, --max-pull and --cables (the file's one
    cable when it has one)."""
    if kind == "tension" and max_pull is not None:
        raise InputError(
            "--max-pull bounds held pulls: add --inputs pull, or give --max-tension", field="option --max-pull"
        )
    if kind == "pull" and max_tension is not None:
        raise InputError("--max-tension bounds tensions: give --inputs tension", field="option --max-tension")
    upper = max_tension if kind == "tension" else max_pull
    if upper is not None and not upper > 0:
        raise InputError(
            f"{upper:g} is not a bound above 0",
            field="option --max-tension" if kind == "tension" else "option --max-pull",
        )
    names = _parse_names(cables)
    if names is None:
        if len(spec.cables) != 1:
            raise InputError(
                f"this file has cables {', '.join(spec.names)}: name the cables that act with --cables A,B",
                field="option --cables",
            )
        names = [spec.cables[0].name]
    return upper, names


def _parse_phis(text: str | None) -> list[float] | None:
    if text is None:
        return None
    parts = [t for t in text.split(",") if t.strip()]
    if not parts:
        raise InputError(f"{text!r} gives no angles (write them like 0,30,-30)", field="option --phi")
    return [number(t, "option --phi", "an angle in degrees") for t in parts]


#: Why a design search ended unsettled (``Design.stopped_by``), for the summary line.
_STOPPED = {
    "work": "its work budget (--work) ran out",
    "seconds": "its time (--budget) ran out",
    "resolution": "a routing's pulls next to a point where its shape moves without bound (such as its "
    "largest pull) could not be settled at the finest step; more work does not help",
}


@app.command()
@routing_argument
@click.option("--tip", metavar="X Y Z", nargs=3, type=strict_float, required=True, help="Target tip point, mm.")
@normal_option
@weight_option
@click.option("--cables", metavar="A,B", help="Several cables: the cables to pull (the others stay free).")
@click.option(
    "-o",
    "--output",
    metavar="PATH",
    callback=stdout_option,
    help="Profile CSV at the best pull; '-' for stdout. Default outputs/<stem>_reach.csv.",
)
@json_option
@model_option
@inputs_option
@max_tension_option
@max_pull_option
@elements_option
@friction_option
@max_iterations_option
@clean_errors
def reach(
    routing_file: Path,
    tip: tuple[float, float, float],
    normal: tuple[float, float, float] | None,
    weight: float,
    cables: str | None,
    output: str | None,
    json_: bool,
    model: Model,
    inputs: Inputs | None,
    max_tension: float | None,
    max_pull: float | None,
    elements: int,
    friction: float | None,
    max_iterations: int | None,
) -> None:
    """Find the pull whose tip comes closest to a target point; write the profile there.

    One cable: the global best pull, certified to 1e-6 mm given an estimated curvature bound
    (estimated, not proved; the bounds used are reported).
    Several cables: --cables names the cables to pull; a grid and local refinement, not certified.

    --model mechanics: the rod with the file's loads and friction, for the --inputs (tension or pull)
    of the --cables, at most --max-tension or --max-pull; a local search, not certified.

    A cable with a pull law (pull_scale, pull_offset_mm) is searched in effective pulls and its
    pull reported as the given one, (effective + offset) / scale: what -d takes.

    Example: cablebot reach routings/paper_mixed.yaml --tip 30 70 150
    """
    from ..output import document, file_target, json_text, profile_csv, write_text

    if json_ and output == "-":
        raise InputError("--json prints JSON on stdout; give -o a file for the CSV", field="option -o")
    spec = load(routing_file)
    if output is not None:
        file_target(output, spec.files)  # the routing file and the robot file it names
    if model is Model.mechanics:
        return _reach_rod(
            with_friction(spec, friction), routing_file, tip, normal, cables, output, json_, inputs, max_tension,
            max_pull, elements, max_iterations,
        )  # fmt: skip
    figures_needing = "--model mechanics"
    refuse_unused(
        inputs=figures_needing, max_tension=figures_needing, max_pull=figures_needing, elements=figures_needing,
        friction=figures_needing, max_iterations=figures_needing,
    )  # fmt: skip
    needs_mechanics(spec, {}, False)  # reach solves the kinematic model: no loads, no friction
    target = _target(tip, normal, weight)
    names = _parse_names(cables)
    path = output or f"outputs/{spec.stem}_reach.csv"
    body = {
        "routing_file": str(routing_file),
        "target_mm": target.tip_mm.tolist(),
        "target_normal": None if normal is None else target.normal.tolist(),
        "weight_mm": None if normal is None else target.weight_mm,
    }
    lone = len(spec.cables) == 1 and spec.cables[0].last_disk(spec.robot) == spec.robot.n
    if not lone or (names and names != [spec.cables[0].name]):
        if names is None and len(spec.cables) == 1:  # one cable that ends part-way
            names = [spec.cables[0].name]
        if names is None:
            raise InputError(
                f"this file has cables {', '.join(c.name for c in spec.cables)}: name the cables to "
                "pull with --cables A,B",
                field="option --cables",
            )
        if normal is not None:
            raise InputError("--normal is for one cable", field="option --normal")
        from ..inverse.reach_cables import reach_cables

        several = reach_cables(spec.robot, spec.cables, names, target.tip_mm)
        shape = spec.solve(several.pulls_mm)
        body |= {
            "pull_mm": None,
            "pulls_mm": several.pulls_mm,
            "tip_mm": shape.tip.tolist(),
            "distance_mm": several.distance_mm,
            "error_mm": several.distance_mm,
            "max_pull_mm": None,
            "certified": False,
            "lower_bound_mm": None,
            "speed_bound_mm_per_mm": None,
            "curvature_bound_mm_per_mm2": None,
            "pulls_solved": several.evaluations,
        }
        summary = (
            f"pulls {', '.join(f'{k} {v:.6f} mm' for k, v in several.pulls_mm.items())}",
            several.distance_mm,
            "not certified (a grid of pulls, then Gauss-Newton)",
        )
    else:
        from ..inverse.reach import reach_lone_cable

        found, shape = reach_lone_cable(spec, target)
        body |= {
            "pull_mm": found.pull_mm,
            "pulls_mm": {spec.cables[0].name: found.pull_mm},
            "tip_mm": shape.tip.tolist(),
            "distance_mm": found.tip_error_mm,
            "error_mm": found.error_mm,
            "max_pull_mm": shape.max_pull_mm,
            "certified": found.certified,
            "lower_bound_mm": found.lower_bound_mm,
            "speed_bound_mm_per_mm": found.speed_bound_mm_per_mm,
            "curvature_bound_mm_per_mm2": found.curvature_bound_mm_per_mm2,
            "pulls_solved": found.evaluations,
        }
        how = (
            f"certified given the estimated bounds: no pull does better than {found.lower_bound_mm:.7f} mm"
            if found.certified
            else f"NOT certified: given the estimated bounds, a pull could do better by at most "
            f"{found.error_mm - found.lower_bound_mm:.3g} mm"
        )
        summary = (
            f"best pull {found.pull_mm:.6f} mm",
            found.error_mm,
            f"{how} (tip speed bound {found.speed_bound_mm_per_mm:.4g} mm/mm, curvature bound "
            f"{found.curvature_bound_mm_per_mm2:.4g} mm/mm^2, estimated; {found.evaluations} pulls solved)",
        )
    write_text(path, profile_csv(shape), inputs=spec.files)
    if json_:
        click.echo(
            json_text(document({"command": "reach"} | body | {"output": None if path == "-" else path})), nl=False
        )
        return
    t = shape.tip
    err.print(
        f"{routing_file}: {summary[0]} puts the tip at ({t[0]:.4f}, {t[1]:.4f}, {t[2]:.4f}) mm, "
        f"{summary[1]:.6f} mm from the target"
    )
    err.print(f"  {summary[2]}")
    if path != "-":
        err.print(f"  wrote {path}")


def _reach_rod(
    spec, routing_file, tip, normal, cables, output, json_, inputs, max_tension, max_pull, elements, max_iterations
) -> None:  # fmt: skip
    """reach --model mechanics: the rod's inputs for a target tip, a local search."""
    from ..inverse.reach_rod import reach_rod
    from ..output import document, json_text, profile_csv, write_text
    from .limits import check_elements

    if normal is not None:
        raise InputError("--normal is for the kinematic model's one cable", field="option --normal")
    kind = (inputs or Inputs.tension).value
    upper, names = _acting(spec, kind, max_tension, max_pull, cables)
    check_elements(elements, spec.robot)
    target = check_point(tip)
    path = output or f"outputs/{spec.stem}_reach.csv"
    with progress("searching", 1):
        found = reach_rod(spec, names, target, kind, upper, elements, rod_settings(max_iterations))
    shape = found.shape
    unit = "N" if kind == "tension" else "mm"
    jac_unit = "mm_per_N" if kind == "tension" else "mm_per_mm"
    write_text(path, profile_csv(shape), inputs=spec.files)
    if json_:
        body = {
            "command": "reach",
            "routing_file": str(routing_file),
            "target_mm": target.tolist(),
            "target_normal": None,
            "weight_mm": None,
            "pull_mm": None,
            "pulls_mm": found.inputs if kind == "pull" else {},
            "tip_mm": shape.tip.tolist(),
            "distance_mm": found.distance_mm,
            "error_mm": found.distance_mm,
            "max_pull_mm": None,
            "certified": False,
            "lower_bound_mm": None,
            "speed_bound_mm_per_mm": None,
            "curvature_bound_mm_per_mm2": None,
            "pulls_solved": found.evaluations,
            "model": "mechanics",
            "inputs": kind,
            "tensions_N": found.inputs if kind == "tension" else None,
            f"jacobian_{jac_unit}": {k: v.tolist() for k, v in found.jacobian.items()},
            "tension_norm_N": found.tension_norm_N,
            "least_norm": found.least_norm,
            "upper_bound": upper,
            "at_bound": found.at_bound,
            "global": False,
            "search": "local: bounded least squares from a few starts (then SLSQP for the least tension norm)",
            "starts": found.starts,
            "output": None if path == "-" else path,
        }
        click.echo(json_text(document(body)), nl=False)
        return
    t = shape.tip
    values = ", ".join(f"{k} {v:.6g} {unit}" for k, v in found.inputs.items())
    err.print(
        f"{routing_file}: {values} put the rod's tip at ({t[0]:.4f}, {t[1]:.4f}, {t[2]:.4f}) mm, "
        f"{found.distance_mm:.3g} mm from the target"
    )
    least = "; the smallest tension norm among the inputs that reach it" if found.least_norm else ""
    bound = f"; at the bound {upper:g} {unit}: {', '.join(found.at_bound)}" if found.at_bound else ""
    err.print(
        f"  a LOCAL answer, not certified as the global best ({found.starts} start(s), {found.evaluations} shapes "
        f"solved){least}{bound}; tension norm {found.tension_norm_N:.6g} N"
    )
    for name, column in found.jacobian.items():
        err.print(f"  d tip / d {name}: ({column[0]:.6g}, {column[1]:.6g}, {column[2]:.6g}) mm per {unit}")
    if path != "-":
        err.print(f"  wrote {path}")


@app.command()
@click.argument(
    "robot_file", metavar="ROBOT.yaml", help="A file with a robot: mapping.", type=click.Path(path_type=Path)
)
@tip_option
@normal_option
@weight_option
@click.option(
    "--target",
    metavar="PROFILE.csv",
    type=click.Path(path_type=Path),
    help="Target profile: disk,x_mm,y_mm,z_mm for every disk.",
)
@click.option(
    "--top",
    metavar="K",
    type=positive_int,
    default=5,
    help="How many designs to keep: the K best distinct routings, each rank certified or its gap given.",
)
@click.option("--max-phi", metavar="DEG", type=strict_float, help="Allow only |phi| <= DEG.")
@click.option("--phi", metavar="LIST", help="The angles allowed, degrees, e.g. 0,30,-30.")
@click.option(
    "--physical", is_flag=True, help="Only shapes that stay above the base plane and whose disks do not meet."
)
@model_option
@click.option(
    "--candidates", metavar="K", type=positive_int, default=50, help="--model mechanics: kinematic designs re-ranked."
)
@friction_option
@click.option(
    "-o",
    "--output",
    metavar="DIR",
    type=click.Path(path_type=Path),
    help="Folder for design_1.yaml ... Default outputs/<stem>_design/.",
)
@workers_option
@scheduler_option
@click.option(
    "--work",
    metavar="PASSES",
    type=positive_int,
    help="Work budget: meet-in-the-middle passes, each one ratio (about 0.4 s on the paper's robot; a family "
    "bound or a ball query counts as one). Decides certification the same on any machine. Default from the "
    "robot's size: 30 on the paper's robot, about 10 s. A budget below the first grid's size still does the "
    "first grid.",
)
@click.option(
    "--budget",
    metavar="SECONDS",
    type=strict_float,
    help="Wall-clock cap on the search. The work budget (chains) decides certification on any machine; "
    "when this cap stops the search first, the result depends on the machine (the JSON's stopped_by says).",
)
@json_option
@clean_errors
def design(
    robot_file: Path,
    tip: tuple[float, float, float] | None,
    normal: tuple[float, float, float] | None,
    weight: float,
    target: Path | None,
    top: int,
    max_phi: float | None,
    phi: str | None,
    physical: bool,
    model: Model,
    candidates: int,
    friction: float | None,
    output: Path | None,
    workers: int,
    scheduler: str | None,
    work: int | None,
    budget: float | None,
    json_: bool,
) -> None:
    """Find the routing and pull that best reach a target tip point, pose or profile.

    Searches every routing the robot allows together with the pull and writes the best as
    routing files that `cablebot solve` reads.

    Says whether the first is certified to 1e-6 mm given the estimated bounds the search rests
    on (see docs/inverse.md), or by how much it could be beaten; a target met to 1e-6 mm needs none.

    The mechanics model re-ranks the best kinematic designs with the elastic rod.

    The answer and the certificate do not depend on --workers or --scheduler.

    Example: cablebot design routings/paper_robot.yaml --tip 30 70 150 --top 3
    """
    from ..files.routing_file import load_robot_file, routing_file_text
    from ..inverse.design import design as search
    from ..inverse.halves import check_max_phi
    from ..measure.measured import load_target_profile
    from ..output import document, folder_target, json_text, output_folder

    if (tip is None) == (target is None):
        raise InputError("give --tip X Y Z or --target PROFILE.csv (one of them)", field="target")
    refuse_unused(
        candidates=None if model is Model.mechanics else "--model mechanics",
        friction=None if model is Model.mechanics else "--model mechanics",
    )
    from ..robot.cabling import Cable, check_friction

    if friction is not None:
        check_friction(friction, "friction")
    folder = output or Path("outputs") / f"{Path(robot_file).stem}_design"
    inputs = {"robot_file": robot_file, "target_file": target}
    folder_target(folder, DESIGN_FILES, inputs.values())
    robot, _name, loads = load_robot_file(robot_file)
    if not loads.empty and model is not Model.mechanics:
        raise InputError("the kinematic model has no forces: a file with loads needs --model mechanics", field="loads")
    check_max_phi(max_phi)  # before any work
    check_scheduler(scheduler, workers)
    if budget is not None and not budget > 0:
        raise InputError(f"--budget must be a positive number of seconds, got {budget:g}", field="option --budget")
    goal = _target(tip, normal, weight, load_target_profile(target, robot.n) if target is not None else None)
    began = time.perf_counter()
    keep = max(top, candidates) if model is Model.mechanics else top
    bar = progress("searching", 1)
    with bar as advance:
        result = search(
            robot,
            target=goal,
            top=keep,
            phis_deg=_parse_phis(phi),
            max_phi_deg=max_phi,
            physical=physical,
            progress=advance,
            workers=workers,
            scheduler=scheduler,
            max_passes=work,
            budget_s=budget,
            on_gap=lambda gap: bar.note(f"the first design could be beaten by {gap:.3g} mm at most"),
        )
    designs: list[tuple[Candidate, RodCandidate | None]] = [(c, None) for c in result.candidates]
    if model is Model.mechanics:
        from ..inverse.rerank import rerank

        with progress("re-ranking with the rod", len(designs)) as advance:
            reranked = rerank(robot, result.candidates, goal, progress=advance, loads=loads, friction=friction or 0.0)
        designs = [(r.candidate, r) for r in reranked.candidates]
        for phis in reranked.dropped:
            err.warn(f"left out: the rod has no equilibrium at any pull for the routing phi {list(phis)}")
        if not designs:
            raise SolverError("the rod could not solve any of the candidates (each one is named above)")
    designs = designs[:top]
    elapsed = time.perf_counter() - began
    what = goal.describe() if target is None else f"profile {target}"
    entries: list[dict[str, Any]] = []
    with output_folder(folder, DESIGN_FILES, inputs.values()) as out:
        for k, (cand, rod) in enumerate(designs, start=1):
            path = folder / f"design_{k}.yaml"
            pull = cand.pull_mm if rod is None else rod.rod_pull_mm
            error = cand.error_mm if rod is None else rod.rod_error_mm
            label = "" if rod is None else " (elastic rod model)"
            out.write_text(
                path.name,
                routing_file_text(
                    robot,
                    (Cable("cable", 0, cand.routing, friction=friction or 0.0),) if friction else cand.routing.phi_deg,
                    f"design_{k}",
                    [
                        f"cablebot design, candidate {k} of {len(designs)} for {what}",
                        f"pull {pull:.6f} mm: error {error:.6f} mm{label}",
                        f"try: cablebot solve {path} -d {float(pull)!r}"
                        + ("" if rod is None else " --model mechanics"),
                    ],
                    loads=loads,
                ),
            )
            tip_ref = goal.tip_point
            shape = cand.profile if rod is None else rod.rod_profile
            rms = None if goal.profile_mm is None else float(goal.error(shape.points, shape.frames))
            entry = {
                "rank": k,
                "phi": list(cand.routing.phi_deg),
                "pull_mm": pull,
                "error_mm": error,
                "tip_error_mm": float(((shape.tip - tip_ref) ** 2).sum() ** 0.5),
                "profile_rms_mm": rms,
                "file": str(path),
                "kinematic_pull_mm": cand.pull_mm,
                "kinematic_error_mm": cand.error_mm,
                "rod_pull_mm": None if rod is None else rod.rod_pull_mm,
                "rod_error_mm": None if rod is None else rod.rod_error_mm,
                "certified": cand.certified,
                "gap_mm": cand.gap_mm,
            }
            entries.append(entry)
        out.write_text("run.json", run_json(inputs))
    search_doc = {
        "routings_searched": result.routings_searched,
        "ratios": result.ratios,
        "work": result.work,
        "routings_searched_one_by_one": result.survivors,
        "certified": result.certified,
        "certified_ranks": result.certified_ranks,
        "lower_bound_mm": result.lower_bound_mm,
        "gap_mm": result.gap_mm,
        "stopped_by": result.stopped_by,
        "tol_mm": result.tol_mm,
        "allowed_phi_deg": list(result.phis_deg),
        "physical": physical,
        "model": str(model),
    }
    if json_:
        goal_doc = {
            "tip_mm": None if tip is None else list(tip),
            "profile_file": None if target is None else str(target),
            "normal": None if normal is None else goal.normal.tolist(),
            "weight_mm": None if normal is None else goal.weight_mm,
        }
        body = {
            "command": "design",
            "robot_file": str(robot_file),
            "target": goal_doc,
            "routings_searched": result.routings_searched,
            "designs": entries,
            "search": search_doc,
        }
        click.echo(json_text(document(body, {"search_s": elapsed})), nl=False)
    if result.ratios == 0:  # a profile on a big robot: fitted, not searched exhaustively (fit.py)
        err.print(
            f"{robot_file}: of {result.routings_searched:,} routings ({len(result.phis_deg)} angles), the "
            f"{result.survivors:,} that fit the profile best disk by disk searched one by one, in "
            f"{elapsed:.1f} s"
        )
    else:
        err.print(
            f"{robot_file}: searched {result.routings_searched:,} routings ({len(result.phis_deg)} angles) at "
            f"{result.ratios} shortening ratios, {result.survivors:,} one by one, in {elapsed:.1f} s"
        )
    if model is Model.mechanics:
        err.print(
            f"  the kinematic search {'is' if result.certified else 'is NOT'} certified (given the estimated "
            "bounds); the rod re-ranking "
            f"of its best {len(result.candidates)} is not (a local search of each pull)"
        )
    elif result.certified and entries and entries[0]["kinematic_error_mm"] <= result.tol_mm:
        err.print(f"  certified: the first design meets the target to {result.tol_mm:g} mm (no error is below 0)")
    elif result.certified:
        err.print(
            f"  certified given the estimated bounds (docs/inverse.md): no routing and pull beats the first design by "
            f"more than {result.tol_mm:g} mm"
        )
    else:
        why = (
            "a profile on a robot this big is searched from routings fitted disk by disk, with no lower bound"
            if result.ratios == 0
            else f"the search's lower bound is {result.lower_bound_mm:.6g} mm: " + _STOPPED[result.stopped_by or "work"]
        )
        err.print(
            f"  NOT certified: given the estimated bounds, a routing could beat the first design by at most "
            f"{result.gap_mm:.6g} mm ({why})"
        )
    if model is not Model.mechanics and len(result.candidates) > 1:
        ranks = result.certified_ranks
        err.print(
            f"  ranks 1 to {ranks} are certified as the {ranks} best routings, in order"
            if ranks
            else "  no rank of the list is certified: each says by how much a routing left out could beat it"
        )
    if entries and entries[0]["error_mm"] > 1e-3:
        if model is Model.mechanics:  # the bound is the kinematic model's: it says nothing of the rod's
            if result.lower_bound_mm > 1e-3:
                err.print(
                    f"  the kinematic model cannot meet the target: no routing and pull comes closer than "
                    f"{result.lower_bound_mm:.4f} mm in it (given the estimated bounds); the rod's closest "
                    f"design is {entries[0]['error_mm']:.4f} mm from it"
                )
        elif result.lower_bound_mm > 1e-3:  # a bound above zero: no design can meet the target
            err.print(
                f"  the target is not met: no routing and pull comes closer than "
                f"{result.lower_bound_mm:.4f} mm (given the estimated bounds); the closest design is "
                f"{entries[0]['error_mm']:.4f} mm from it"
            )
        else:  # the bound is 0: a design that meets the target may exist, this search did not find it
            err.print(
                f"  no design found that meets the target: the closest found is {entries[0]['error_mm']:.4f} mm "
                f"from it, and the search's lower bound is {result.lower_bound_mm:.4g} mm (gap "
                f"{result.gap_mm:.4g} mm)"
            )
    for e in entries:
        both = (
            f" (kinematic: pull {e['kinematic_pull_mm']:.4f} mm, error {e['kinematic_error_mm']:.4f} mm)"
            if e["rod_error_mm"] is not None
            else ""
        )
        gap = "" if e["certified"] or e["rod_error_mm"] is not None else f"  (could be beaten by {e['gap_mm']:.3g} mm)"
        err.print(
            f"  {e['rank']}. phi {e['phi']}  pull {e['pull_mm']:.4f} mm  error {e['error_mm']:.4f} mm"
            f"{both}{gap}  -> {e['file']}"
        )


#: The files track writes into its folder (the set replaced as a whole).
TRACK_FILES = ("inputs.csv", "tip.csv", "track.png", "run.json")


@app.command()
@routing_argument
@click.argument(
    "path_file",
    metavar="PATH.csv",
    help="Waypoints: tip_x_mm,tip_y_mm,tip_z_mm (a pose: and normal_x,normal_y,normal_z), one a row.",
    type=click.Path(path_type=Path),
)
@click.option("--cables", metavar="A,B", help="The cables that act (the others stay free).")
@model_option
@inputs_option
@max_tension_option
@max_pull_option
@elements_option
@friction_option
@max_iterations_option
@weight_option
@click.option(
    "-o",
    "--output",
    metavar="DIR",
    type=click.Path(path_type=Path),
    help="Folder for inputs.csv, tip.csv and track.png. Default outputs/<stem>_track/.",
)
@figures.size_option
@json_option
@clean_errors
def track(
    routing_file: Path,
    path_file: Path,
    cables: str | None,
    model: Model,
    inputs: Inputs | None,
    max_tension: float | None,
    max_pull: float | None,
    elements: int,
    friction: float | None,
    max_iterations: int | None,
    weight: float,
    output: Path | None,
    size: figures.Size,
    json_: bool,
) -> None:
    """Find the inputs that carry the tip along a path: inputs.csv, tip.csv and a figure.

    Each waypoint is solved from the last one's inputs (a local search; the first as reach
    finds it), so the table of inputs is continuous and runs through sweep --inputs.
    A waypoint not reached to 1e-6 mm is reported, its closest inputs written, and the exit
    code is 3 once the tables are written.

    Example: cablebot track routings/two_section.yaml docs/examples/two_section_path.csv
    --model mechanics --cables s1a,s2b --elements 4
    """
    import numpy as np

    from ..inverse.track import TRACK_TOL_DEG, TRACK_TOL_MM
    from ..inverse.track import track as follow
    from ..measure.measured import load_path
    from ..output import csv_text, document, folder_target, json_text, output_folder
    from .limits import check_elements

    spec = with_friction(load(routing_file), friction) if model is Model.mechanics else load(routing_file)
    folder = output or Path("outputs") / f"{spec.stem}_track"
    read = (*spec.files, path_file)
    folder_target(folder, TRACK_FILES, read)
    mechanics = model is Model.mechanics
    needing = "--model mechanics"
    refuse_unused(
        inputs=None if mechanics else needing, max_tension=None if mechanics else needing,
        elements=None if mechanics else needing, friction=None if mechanics else needing,
        max_iterations=None if mechanics else needing,
    )  # fmt: skip
    needs_mechanics(spec, {}, mechanics)
    kind = (inputs or (Inputs.tension if mechanics else Inputs.pull)).value
    upper, names = _acting(spec, kind, max_tension, max_pull, cables)
    if mechanics:
        check_elements(elements, spec.robot)
    waypoints, normals = load_path(path_file)
    refuse_unused(weight=None if normals is not None else "normal columns in PATH.csv")
    style = figures.figure_style(size, None, None, False)
    began = time.perf_counter()
    with progress("tracking", len(waypoints)) as advance:
        found = follow(
            spec, names, waypoints, str(model), kind, upper, elements if mechanics else None,
            rod_settings(max_iterations) if mechanics else None, advance, normals=normals, weight_mm=weight,
        )  # fmt: skip
    elapsed = time.perf_counter() - began
    suffix = "_tension_N" if kind == "tension" else "_pull_mm"
    rows = np.arange(1, len(waypoints) + 1, dtype=float)[:, None]
    flags = found.reached.astype(float)[:, None]
    pose_names: list[str] = []
    pose_cells = np.empty((len(waypoints), 0))
    target_names: list[str] = []
    target_cells = np.empty((len(waypoints), 0))
    if normals is not None:
        assert found.normals is not None and found.angle_errors_deg is not None
        pose_names = ["normal_x", "normal_y", "normal_z", "angle_error_deg"]
        pose_cells = np.hstack([found.normals, found.angle_errors_deg[:, None]])
        target_names = ["target_normal_x", "target_normal_y", "target_normal_z"]
        target_cells = normals
    inputs_text = csv_text(
        ["row", *(n + suffix for n in names), "error_mm", *pose_names[3:], "reached"],
        np.hstack([rows, found.inputs, found.errors_mm[:, None], pose_cells[:, 3:], flags]),
        integer_column=0,
    )
    tip_text = csv_text(
        [
            "row", "target_x_mm", "target_y_mm", "target_z_mm", *target_names, "tip_x_mm", "tip_y_mm", "tip_z_mm",
            *pose_names[:3], "error_mm", *pose_names[3:], "reached",
        ],
        np.hstack([
            rows, waypoints, target_cells, found.tips, pose_cells[:, :3], found.errors_mm[:, None], pose_cells[:, 3:],
            flags,
        ]),
        integer_column=0,
    )  # fmt: skip
    with output_folder(folder, TRACK_FILES, read) as out:
        out.write_text("inputs.csv", inputs_text)
        out.write_text("tip.csv", tip_text)
        from ..plotting.track import track_figure

        with out.open("track.png", binary=True) as f:
            track_figure(
                waypoints, found.tips, found.inputs, names, "N" if kind == "tension" else "mm", found.reached,
                spec.name or spec.stem, f, style=style, fmt="png",
            )  # fmt: skip
        out.write_text("run.json", run_json({"routing_file": routing_file, "path_file": path_file}))
    files = [str(folder / name) for name in ("inputs.csv", "tip.csv", "track.png")]
    if json_:
        body = {
            "command": "track",
            "routing_file": str(routing_file),
            "path_file": str(path_file),
            "model": str(model),
            "inputs": kind,
            "cables": names,
            "waypoints": len(waypoints),
            "max_error_mm": float(found.errors_mm.max()),
            "max_angle_error_deg": None if found.angle_errors_deg is None else float(found.angle_errors_deg.max()),
            "weight_mm": None if normals is None else weight,
            "unreached": found.unreached,
            "tolerance_mm": TRACK_TOL_MM,
            "shapes_solved": found.shapes_solved,
            "files": files,
        }
        click.echo(json_text(document(body, {"track_s": elapsed})), nl=False)
    else:
        err.print(
            f"{routing_file}: {len(waypoints)} waypoints tracked in {elapsed:.2f} s ({found.shapes_solved} shapes "
            f"solved); largest error {found.errors_mm.max():.3g} mm"
            + ("" if found.angle_errors_deg is None else f", {found.angle_errors_deg.max():.3g} deg")
        )
        err.print("  wrote " + ", ".join(out.shown_paths()))
    if found.unreached:
        shown = ", ".join(str(i + 1) for i in found.unreached[:10]) + (" ..." if len(found.unreached) > 10 else "")
        err.print(
            f"  error: {len(found.unreached)} waypoint(s) not reached to {TRACK_TOL_MM:g} mm"
            f"{'' if normals is None else f' and {TRACK_TOL_DEG:g} deg'} (rows {shown}); "
            "their closest inputs are written"
        )
        raise SystemExit(3)
