"""Reading routing files (YAML): every problem reported as ``file:line: field: what is wrong``.

The file is read as YAML nodes by yaml_nodes.Reader (every value keeps its line; scalars are
read from their own text, not by PyYAML's YAML 1.1 rules; a repeated key is an error); this
module says what a routing file and a robot file hold, and writes one back.
"""

from __future__ import annotations

from pathlib import Path

import yaml

from ..api.spec import Spec
from ..errors import InputError
from ..robot.cabling import (  # (not .cables: its solver is imported when it solves)
    Cable,
    check_cables,
    check_friction,
    check_pull_offset,
    check_pull_scale,
    shared_hole,
)
from ..robot.loads import NO_LOADS, DiskForce, Loads
from ..robot.model import Robot, Routing
from .yaml_nodes import Reader, build_located, quote_scalar, yaml_text

TOP_KEYS = ("robot", "routing", "cables", "loads", "name", "description")
PULL_LAW_KEYS = ("pull_scale", "pull_offset_mm")
CABLE_KEYS = ("name", "start_hole", "phi", "end_disk", "friction", *PULL_LAW_KEYS)
CABLE_REQUIRED = ("name", "start_hole", "phi")
LOAD_KEYS = ("tip_force_N", "tip_moment_Nmm", "gravity_m_s2", "backbone_mass_g", "disk_mass_g", "disk_forces_N")
ROBOT_KEYS = (
    "L0",
    "n",
    "a",
    "holes",
    "disk_radius",
    "disk_thickness",
    "nu",
    "E",
    "backbone_diameter",
    "spacing_mm",
    "hole_offset_deg",
)
ROBOT_REQUIRED = ("L0", "n", "a", "holes")
#: Robot keys that take a list (one value per disk, or per segment for spacing_mm) or a number.
ROBOT_LISTS = ("a", "disk_radius", "spacing_mm", "hole_offset_deg")
ROUTING_KEYS = ("phi", "friction", *PULL_LAW_KEYS)
#: Names people reach for, and the key they mean (for "did you mean" hints).
_KEY_ALIASES = {
    "length": "L0",
    "l0": "L0",
    "backbone_length": "L0",
    "segments": "n",
    "disks": "n",
    "radius": "a",
    "hole_radius": "a",
    "hole_count": "holes",
    "angles": "phi",
}


def _read_robot(reader: Reader, value: yaml.Node, key_node: yaml.Node) -> Robot:
    if isinstance(value, yaml.ScalarNode):
        # a path to a file that holds `robot:`, relative to this file
        shown = str(Path(reader.shown).parent / value.value)
        problem = _not_a_file(reader.path.parent / value.value)
        if problem:
            looked = f" (looked for {shown})" if len(shown) <= 200 and shown.isprintable() else ""
            raise reader.error(value, "robot", f"robot file {quote_scalar(value.value)} {problem}{looked}")
        target = (reader.path.parent / value.value).resolve()
        inner = Reader(target, shown, _KEY_ALIASES)
        top = inner.mapping(inner.compose(), "", ("robot", "name", "description"))
        if "robot" not in top:
            raise inner.error(None, "robot", "missing (a robot file holds a robot: mapping)").located(line=1)
        if isinstance(top["robot"][1], yaml.ScalarNode):
            raise inner.error(
                top["robot"][1], "robot", "a robot file holds the robot: mapping itself, not another path"
            )
        return _read_robot(inner, top["robot"][1], top["robot"][0])
    keys = reader.mapping(value, "robot", ROBOT_KEYS)
    missing = [k for k in ROBOT_REQUIRED if k not in keys and not (k == "L0" and "spacing_mm" in keys)]
    if missing:
        raise reader.error(key_node, "robot", f"missing {', '.join(missing)} (a robot needs L0, n, a, holes)")
    values: dict[str, object] = {"L0": None}
    nodes = {}
    for k, (_, v) in keys.items():
        field = f"robot.{k}"
        nodes[field] = v
        if k in ROBOT_LISTS and isinstance(v, yaml.SequenceNode):
            if not v.value:
                raise reader.error(v, field, "the list is empty (one value per disk, per segment for spacing_mm)")
            values[k] = [reader.number(item, f"{field}[{i}]") for i, item in enumerate(v.value)]
            nodes |= {f"{field}[{i}]": item for i, item in enumerate(v.value)}
        else:
            values[k] = reader.number(v, field)
    return build_located(reader, nodes, lambda: Robot(**values))  # type: ignore[arg-type]  # Robot checks the types


def _read_phi(reader: Reader, phi_node: yaml.Node, field: str, robot: Robot) -> Routing:
    """A routing from its phi node: one number for every segment, or one per segment."""
    phis, nodes = reader.numbers(phi_node, field)
    if not isinstance(phi_node, yaml.SequenceNode):  # one number: every segment, reported as the one
        return build_located(reader, {field: phi_node}, lambda: Routing.for_robot(robot, phis[0]), lambda _f: field)
    field_nodes = {field: phi_node} | {f"{field}[{i}]": n for i, n in enumerate(nodes)}
    return build_located(
        reader,
        field_nodes,
        lambda: Routing.for_robot(robot, phis),
        lambda f: field + f[len("routing.phi") :] if f and f.startswith("routing.phi") else f,
    )


def _read_friction(reader: Reader, keys: dict, where: str) -> float:
    """A cable's friction coefficient mu (docs/mechanics.md, "Friction at the holes"), 0 when not given."""
    if "friction" not in keys:
        return 0.0
    node, field = keys["friction"][1], f"{where}.friction"
    mu = reader.number(node, field)
    return build_located(reader, {field: node}, lambda: check_friction(mu, field))


def _read_pull_law(reader: Reader, keys: dict, where: str) -> tuple[float, float]:
    """A cable's pull law (Cable.pull_scale, pull_offset_mm), the defaults 1 and 0 when not given."""
    law = []
    for key, check, default in (("pull_scale", check_pull_scale, 1.0), ("pull_offset_mm", check_pull_offset, 0.0)):
        if key not in keys:
            law.append(default)
            continue
        node, field = keys[key][1], f"{where}.{key}"
        value = reader.number(node, field)
        law.append(build_located(reader, {field: node}, lambda c=check, v=value, f=field: c(v, f)))
    return law[0], law[1]


def _read_routing(reader: Reader, value: yaml.Node, key_node: yaml.Node, robot: Robot) -> Cable:
    keys = reader.mapping(value, "routing", ROUTING_KEYS)
    if "phi" not in keys:
        raise reader.error(key_node, "routing.phi", "missing (one angle per segment in degrees, or one for all)")
    scale, offset = _read_pull_law(reader, keys, "routing")
    return Cable(
        "cable",
        0,
        _read_phi(reader, keys["phi"][1], "routing.phi", robot),
        friction=_read_friction(reader, keys, "routing"),
        pull_scale=scale,
        pull_offset_mm=offset,
    )


def _read_cables(reader: Reader, value: yaml.Node, robot: Robot) -> tuple[Cable, ...]:
    if not isinstance(value, yaml.SequenceNode) or not value.value:
        raise reader.error(value, "cables", "expected a list of cables (each with name, start_hole, phi)")
    cables, nodes = [], []
    for i, item in enumerate(value.value):
        where = f"cables[{i}]"
        keys = reader.mapping(item, where, CABLE_KEYS)
        missing = [k for k in CABLE_REQUIRED if k not in keys]
        if missing:
            raise reader.error(item, where, f"missing {', '.join(missing)} (a cable needs name, start_hole, phi)")
        name = reader.text(keys["name"][1], f"{where}.name")
        start = reader.number(keys["start_hole"][1], f"{where}.start_hole")
        if not start.is_integer():
            raise reader.error(keys["start_hole"][1], f"{where}.start_hole", f"{start:g} is not a hole number")
        routing = _read_phi(reader, keys["phi"][1], f"{where}.phi", robot)
        end: int | None = None
        if "end_disk" in keys:
            number = reader.number(keys["end_disk"][1], f"{where}.end_disk")
            if not number.is_integer() or not 1 <= number <= robot.n:
                raise reader.error(
                    keys["end_disk"][1],
                    f"{where}.end_disk",
                    f"{number:g} is not a disk the cable can end at (1 to n = {robot.n})",
                )
            end = int(number)
        scale, offset = _read_pull_law(reader, keys, where)
        cables.append(
            Cable(
                name=name,
                start_hole=int(start),
                routing=routing,
                end_disk=end,
                friction=_read_friction(reader, keys, where),
                pull_scale=scale,
                pull_offset_mm=offset,
            )
        )
        nodes.append(keys)
    shared = shared_hole(robot, cables)  # reported at the second cable of the two
    field_nodes = {"cables": nodes[shared[1]]["name"][1] if shared else value}
    for i, keys in enumerate(nodes):
        field_nodes |= {f"cables[{i}].{key}": node for key, (_, node) in keys.items()}

    def checked():
        check_cables(robot, tuple(cables))
        return tuple(cables)

    return build_located(reader, field_nodes, checked)


def _read_vector(reader: Reader, node: yaml.Node, field: str) -> list[float]:
    if not isinstance(node, yaml.SequenceNode) or len(node.value) != 3:
        raise reader.error(node, field, "expected a vector of three numbers [x, y, z]")
    return [reader.number(item, f"{field}[{i}]") for i, item in enumerate(node.value)]


def _read_loads(reader: Reader, value: yaml.Node, key_node: yaml.Node, robot: Robot) -> Loads:
    """The loads: mapping (docs/mechanics.md): vectors in the base frame, masses in grams."""
    keys = reader.mapping(value, "loads", LOAD_KEYS)
    args: dict = {}
    nodes = {"loads": key_node} | {f"loads.{k}": v for k, (_, v) in keys.items()}
    for key in ("tip_force_N", "tip_moment_Nmm", "gravity_m_s2"):
        if key in keys:
            args[key] = _read_vector(reader, keys[key][1], f"loads.{key}")
            nodes |= {f"loads.{key}[{i}]": item for i, item in enumerate(keys[key][1].value)}
    for key in ("backbone_mass_g", "disk_mass_g"):
        if key in keys:
            args[key] = reader.number(keys[key][1], f"loads.{key}")
    if "disk_forces_N" in keys:
        items = keys["disk_forces_N"][1]
        if not isinstance(items, yaml.SequenceNode):
            raise reader.error(items, "loads.disk_forces_N", "expected a list of {disk: K, force: [x, y, z]}")
        forces = []
        for i, item in enumerate(items.value):
            where = f"loads.disk_forces_N[{i}]"
            entry = reader.mapping(item, where, ("disk", "force"))
            if "disk" not in entry or "force" not in entry:
                raise reader.error(item, where, "a disk force needs disk and force")
            disk = reader.number(entry["disk"][1], f"{where}.disk")
            if not disk.is_integer():
                raise reader.error(entry["disk"][1], f"{where}.disk", f"{disk:g} is not a disk number")
            force = _read_vector(reader, entry["force"][1], f"{where}.force")  # three numbers
            forces.append(DiskForce(int(disk), (force[0], force[1], force[2])))
            nodes[f"{where}.disk"] = entry["disk"][1]
        args["disk_forces"] = tuple(forces)

    def checked():
        loads = Loads(**args)
        loads.check(robot)
        return loads

    return build_located(
        reader, nodes, checked, lambda f: (f or "").replace("loads.disk_forces[", "loads.disk_forces_N[")
    )


def load_routing_file(path: str | Path) -> Spec:
    """Read and check a routing file.

    Parameters
    ----------
    path : str or pathlib.Path
        A YAML file with ``robot:`` (a mapping, or the path of a robot file relative to this
        one) and ``routing:`` (one cable) or ``cables:`` (several); units mm and degrees.

    Returns
    -------
    Spec
        ``robot``, ``cables`` (a tuple of Cable; one, named ``cable``, for ``routing:``),
        ``routing`` (the first cable's), ``loads``, ``name``, ``description``, ``path``, ``stem``.

    Raises
    ------
    InputError
        The file is missing, not YAML, or wrong: the message is ``file:line: field: message``.
    """
    path = Path(path)
    reader = Reader(path, str(path), _KEY_ALIASES)
    top = reader.mapping(reader.compose(), "", TOP_KEYS)
    if "robot" not in top:
        raise InputError("missing (a routing file needs robot: and routing:)", source=str(path), line=1, field="robot")
    robot = _read_robot(reader, top["robot"][1], top["robot"][0])
    if "routing" not in top and "cables" not in top:
        raise InputError(
            "missing (a routing file needs robot: and routing:, or cables:)", source=str(path), line=1, field="routing"
        )
    if "routing" in top and "cables" in top:
        raise reader.error(top["cables"][0], "cables", "give routing: (one cable) or cables:, not both")
    if "cables" in top:
        cables = _read_cables(reader, top["cables"][1], robot)
    else:
        cables = (_read_routing(reader, top["routing"][1], top["routing"][0], robot),)
    loads = _read_loads(reader, top["loads"][1], top["loads"][0], robot) if "loads" in top else NO_LOADS
    name = reader.text(top["name"][1], "name") if "name" in top else None
    description = reader.text(top["description"][1], "description") if "description" in top else None
    robot_value = top["robot"][1]
    robot_file = (path.parent / robot_value.value).resolve() if isinstance(robot_value, yaml.ScalarNode) else None
    return Spec(
        path=path, robot=robot, cables=cables, name=name, description=description, loads=loads, robot_file=robot_file
    )


def load_robot_file(path: str | Path) -> tuple[Robot, str | None, Loads]:
    """Read a robot file: its ``robot:`` mapping (a routing in the same file is ignored).

    Parameters
    ----------
    path : str or pathlib.Path
        The YAML file.

    Returns
    -------
    tuple of (Robot, str or None, Loads)
        The robot, the file's ``name:``, if any, and its loads (a routing in the same file is
        ignored: design finds one).

    Raises
    ------
    InputError
        As ``load_routing_file``.
    """
    path = Path(path)
    reader = Reader(path, str(path), _KEY_ALIASES)
    top = reader.mapping(reader.compose(), "", TOP_KEYS)
    if "robot" not in top:
        raise InputError("missing (a robot file needs robot:)", source=str(path), line=1, field="robot")
    robot = _read_robot(reader, top["robot"][1], top["robot"][0])
    if "cables" in top:
        raise reader.error(
            top["cables"][0], "cables", "a robot file for design holds one cable's robot: give robot: (and routing:)"
        )
    loads = _read_loads(reader, top["loads"][1], top["loads"][0], robot) if "loads" in top else NO_LOADS
    return robot, reader.text(top["name"][1], "name") if "name" in top else None, loads


def _not_a_file(path: Path) -> str | None:
    """Why ``path`` cannot be read as a robot file (a folder, a device, a name no file can have), or None."""
    import stat

    try:
        mode = path.stat().st_mode
    except ValueError:  # os.stat's own refusal: a NUL character
        return "cannot be a file name (it holds a NUL character)"
    except FileNotFoundError:
        return "does not exist"
    except OSError as e:  # a name too long for the file system, a loop of links, no permission
        return f"cannot be read ({e.strerror or e})"
    if stat.S_ISDIR(mode):
        return "is a folder, not a file"
    return None if stat.S_ISREG(mode) else "is not a regular file (a device, a pipe or a socket)"


def _exact(value: float) -> str:
    """A number as text that reads back as the same float: 180, 8, 27.692307692307693."""
    value = float(value)
    return str(int(value)) if value.is_integer() and abs(value) < 1e16 else repr(value)


def _numbers(values) -> str:
    return "[" + ", ".join(_exact(v) for v in values) + "]"


def _cable_lines(cable: Cable, robot: Robot, where: str, indent: str, lone: bool) -> list[tuple[str, str]]:
    """(field, line) of a cable's keys; the defaults (no end disk, no friction, no pull law) left out."""
    keys: list[tuple[str, str]] = (
        [] if lone else [("name", yaml_text(cable.name)), ("start_hole", str(cable.start_hole))]
    )
    keys.append(("phi", _numbers(cable.routing.phi_deg)))
    if cable.end_disk is not None and not lone:
        keys.append(("end_disk", str(cable.end_disk)))
    for key, default in (("friction", 0.0), ("pull_scale", 1.0), ("pull_offset_mm", 0.0)):
        if getattr(cable, key) != default:
            keys.append((key, _exact(getattr(cable, key))))
    lines = [(f"{where}.{key}", f"{indent}{key}: {value}") for key, value in keys]
    if not lone:  # the list item's dash on its first key
        lines[0] = (lines[0][0], indent[:-2] + "- " + lines[0][1][len(indent) :])
    return lines


def routing_file_text(
    robot: Robot,
    cables,
    name: str | None,
    header: list[str] | tuple[str, ...] = (),
    loads: Loads = NO_LOADS,
    *,
    comments: dict[str, str] | None = None,
    description: str | None = None,
) -> str:
    """A routing file that ``load_routing_file`` (and ``cablebot solve``) reads back exactly.

    Every number is written with all the digits its float needs; a cable's end disk, friction
    and pull law only when they are not the defaults. A lone cable named ``cable`` from hole 0
    to the tip is written as ``routing:``, any other cables as ``cables:``.

    Parameters
    ----------
    robot : Robot
        The robot, written inline.
    cables : sequence of Cable, or sequence of float, shape (n,)
        The cables (a Spec's), or a routing's angles in degrees: one cable from hole 0.
    name : str or None
        The file's ``name:`` (None: none).
    header : sequence of str, optional
        Comment lines for the top of the file (without ``#``).
    loads : Loads, optional
        The loads, written back under ``loads:``.
    comments : dict of str to str, optional
        A comment for the end of a field's line, by the field's path as errors name it:
        ``robot.E``, ``cables[1].friction``, ``loads.disk_mass_g`` (for a ``routing:`` file,
        ``routing.phi`` or ``cables[0].phi``): ``{"robot.E": "95% CI 2.1e5 to 2.3e5"}``.
    description : str, optional
        The file's ``description:``.

    Returns
    -------
    str
        The file's text.

    Raises
    ------
    ValueError
        A comment for a field the file does not write, or one of more than one line.
    """
    if len(cables) and not isinstance(cables[0], Cable):  # a routing's angles: the paper's one cable
        cables = (Cable("cable", 0, Routing.for_robot(robot, [float(p) for p in cables])),)
    # a header line may name a file, whose name can hold a line break: each part its own comment
    lines: list[tuple[str, str]] = [("", f"# {part}") for c in header for part in (c.splitlines() or [""])]
    lines += [("name", f"name: {yaml_text(name)}")] if name is not None else []
    lines += [("description", f"description: {yaml_text(description)}")] if description is not None else []
    lines.append(("robot", "robot:"))
    for key in ROBOT_KEYS:
        value = getattr(robot, key)
        if key == "L0" and robot.spacing_mm is not None:
            continue  # the sum of spacing_mm, written below
        if (
            value is not None
            and not (key == "nu" and value == Robot.nu)
            and not (key == "hole_offset_deg" and value == 0)
        ):
            text = f"[{', '.join(_exact(v) for v in value)}]" if isinstance(value, tuple) else _exact(value)
            lines.append((f"robot.{key}", f"  {key}: {text}"))
    lone = len(cables) == 1 and cables[0].name == "cable" and cables[0].start_hole == 0
    lone = lone and cables[0].last_disk(robot) == robot.n
    if lone:
        lines.append(("routing", "routing:"))
        lines += _cable_lines(cables[0], robot, "routing", "  ", True)
    else:
        lines.append(("cables", "cables:"))
        for i, cable in enumerate(cables):
            lines += _cable_lines(cable, robot, f"cables[{i}]", "    ", False)
    if not loads.empty:
        lines.append(("loads", "loads:"))
        for key in ("tip_force_N", "tip_moment_Nmm", "gravity_m_s2"):
            if (vector := getattr(loads, key)) is not None:
                lines.append((f"loads.{key}", f"  {key}: {_numbers(vector)}"))
        for key in ("backbone_mass_g", "disk_mass_g"):
            if getattr(loads, key):
                lines.append((f"loads.{key}", f"  {key}: {_exact(getattr(loads, key))}"))
        if loads.disk_forces:
            lines.append(("loads.disk_forces_N", "  disk_forces_N:"))
            lines += [
                (f"loads.disk_forces_N[{i}]", f"    - {{disk: {f.disk}, force: {_numbers(f.force_N)}}}")
                for i, f in enumerate(loads.disk_forces)
            ]
    return "\n".join(_commented(lines, comments or {}, lone)) + "\n"


def _commented(lines: list[tuple[str, str]], comments: dict[str, str], lone: bool) -> list[str]:
    """The lines, each field's comment at its end."""
    fields = {field: i for i, (field, _) in enumerate(lines) if field}
    out = [line for _, line in lines]
    for field, comment in comments.items():
        key = "routing." + field[len("cables[0].") :] if lone and field.startswith("cables[0].") else field
        if key not in fields:
            raise ValueError(f"no line for a comment on {field!r} (the file writes {', '.join(fields)})")
        if len(comment.splitlines()) > 1:  # (YAML also breaks lines at U+0085, U+2028, U+2029)
            raise ValueError(f"the comment on {field!r} is more than one line")
        out[fields[key]] += f"  # {comment}"
    return out


def load(path: str | Path) -> Spec:
    """Read a routing file into a Spec, ready to solve: ``cablebot.load(path).solve(pulls=...)``.

    Parameters
    ----------
    path : str or pathlib.Path
        A routing file (docs/routing-file.md).

    Returns
    -------
    Spec

    Raises
    ------
    InputError
        As ``load_routing_file``: ``file:line: field: message``.
    """
    return load_routing_file(path)
