"""The inverse commands: reach (the pull for a target tip) and design (the routing and pull)."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Annotated

import typer

from ..errors import InputError
from .common import (
    JsonOpt,
    RoutingArg,
    TipOpt,
    app,
    check_point,
    clean_errors,
    err,
    load,
    positive_int,
    progress,
    run_json,
    strict_float,
)

#: The files design writes into its folder (the set replaced as a whole).
DESIGN_FILES = ("design_*.yaml", "run.json")


@app.command()
@clean_errors
def reach(
    routing_file: RoutingArg,
    tip: Annotated[tuple[float, float, float], typer.Option("--tip", metavar="X Y Z", help="Target tip point, mm.",
                                                            show_default=False, parser=strict_float)],
    output: Annotated[str | None, typer.Option(
        "-o", "--output", metavar="PATH",
        help="Profile CSV at the best pull; '-' for stdout. Default outputs/<stem>_reach.csv.")] = None,
    json_: JsonOpt = False,
) -> None:
    """Find the pull whose tip comes closest to a target point; write the profile there.

    Example: cablebot reach routings/paper_mixed.yaml --tip 30 70 150
    """

    from ..design import reach as find_pull
    from ..output import document, file_target, json_text, profile_csv, write_text

    if json_ and output == "-":
        raise InputError("--json prints JSON on stdout; give -o a file for the CSV", field="option -o")
    if output is not None:
        file_target(output, [routing_file])
    spec = load(routing_file)
    target = check_point(tip)
    pull, profile, distance = find_pull(spec.robot, spec.routing, target)
    path = output or f"outputs/{spec.stem}_reach.csv"
    write_text(path, profile_csv(profile), inputs=[routing_file])
    if json_:
        typer.echo(json_text(document({"command": "reach", "routing_file": str(routing_file),
                                       "target_mm": target.tolist(), "pull_mm": pull,
                              "tip_mm": profile.tip.tolist(), "distance_mm": distance,
                              "max_pull_mm": profile.max_pull_mm, "output": None if path == "-" else path})),
                   nl=False)
        return
    t = profile.tip
    err.print(f"{routing_file}: best pull {pull:.6f} mm puts the tip at ({t[0]:.4f}, {t[1]:.4f}, {t[2]:.4f}) mm, "
              f"{distance:.4f} mm from the target")
    if path != "-":
        err.print(f"  wrote {path}")


@app.command()
@clean_errors
def design(
    robot_file: Annotated[Path, typer.Argument(metavar="ROBOT.yaml", help="A file with a robot: mapping.",
                                               show_default=False)],
    tip: TipOpt = None,
    target: Annotated[Path | None, typer.Option("--target", metavar="PROFILE.csv",
                                                help="Target profile: disk,x_mm,y_mm,z_mm for every disk.")] = None,
    top: Annotated[int, typer.Option("--top", metavar="K", help="How many designs to keep.",
                                     parser=positive_int)] = 5,
    max_phi: Annotated[float | None, typer.Option("--max-phi", metavar="DEG", help="Allow only |phi| <= DEG.",
                                                  parser=strict_float)] = None,
    output: Annotated[Path | None, typer.Option("-o", "--output", metavar="DIR",
                                                help="Folder for design_1.yaml ... Default outputs/<stem>_design/.")]
    = None,
    json_: JsonOpt = False,
) -> None:
    """Find the routing and pull that best reach a target tip point or profile.

    Searches every routing the robot allows together with the pull, and writes the best as
    routing files that `cablebot solve` reads.

    Example: cablebot design routings/paper_robot.yaml --tip 30 70 150 --top 3
    """

    from ..design import design as search
    from ..measured import load_target_profile
    from ..output import document, folder_target, json_text, output_folder
    from ..routing_file import load_robot_file, routing_file_text

    if (tip is None) == (target is None):
        raise InputError("give --tip X Y Z or --target PROFILE.csv (one of them)", field="target")
    folder = output or Path("outputs") / f"{Path(robot_file).stem}_design"
    inputs = {"robot_file": robot_file, "target_file": target}
    folder_target(folder, DESIGN_FILES, inputs.values())
    robot, _name = load_robot_file(robot_file)
    if max_phi is not None and not (0 <= max_phi < 180):
        raise InputError(f"{max_phi:g} is not an angle in [0, 180) degrees", field="option --max-phi")
    profile = load_target_profile(target, robot.n) if target is not None else None
    began = time.perf_counter()
    with progress("searching", 1) as advance:
        result = search(robot, tip=None if tip is None else check_point(tip), target_profile=profile, top=top,
                        max_phi_deg=max_phi, progress=advance)
    elapsed = time.perf_counter() - began
    what = f"tip ({', '.join(f'{v:g}' for v in tip)}) mm" if tip is not None else f"profile {target}"
    entries = []
    with output_folder(folder, DESIGN_FILES, inputs.values()) as out:
        for k, cand in enumerate(result.candidates, start=1):
            path = folder / f"design_{k}.yaml"
            error = (f"profile RMS error {cand.profile_rms_mm:.6f} mm, " if cand.profile_rms_mm is not None
                     else "") + f"tip error {cand.tip_error_mm:.6f} mm"
            out.write_text(path.name, routing_file_text(robot, cand.routing.phi_deg, f"design_{k}", [
                f"cablebot design, candidate {k} of {len(result.candidates)} for {what}",
                f"pull {cand.pull_mm:.6f} mm: {error}",
                f"try: cablebot solve {path} -d {cand.pull_mm!r}"]))
            entries.append({"rank": k, "phi": list(cand.routing.phi_deg), "pull_mm": cand.pull_mm,
                            "tip_error_mm": cand.tip_error_mm, "profile_rms_mm": cand.profile_rms_mm,
                            "file": str(path)})
        out.write_text("run.json", run_json(inputs))
    if json_:
        body = {"command": "design", "robot_file": str(robot_file),
                "target": {"tip_mm": None if tip is None else list(tip), "profile_file": None if target is None
                           else str(target)},
                "routings_searched": result.routings_searched, "designs": entries}
        typer.echo(json_text(document(body, {"search_s": elapsed})), nl=False)
    err.print(f"{robot_file}: searched {result.routings_searched:,} routings at {result.ratios} shortening ratios "
              f"in {elapsed:.1f} s; refined the best {result.refined} with the solver")
    if entries:
        best = entries[0]["profile_rms_mm"] if entries[0]["profile_rms_mm"] is not None else entries[0]["tip_error_mm"]
        if best > 1e-3:
            err.print(f"  the target is not met: the closest design stays {best:.4f} mm from it")
    for e in entries:
        rms = f"  RMS {e['profile_rms_mm']:.4f} mm" if e["profile_rms_mm"] is not None else ""
        err.print(f"  {e['rank']}. phi {e['phi']}  pull {e['pull_mm']:.4f} mm  tip error "
                  f"{e['tip_error_mm']:.4f} mm{rms}  -> {e['file']}")


