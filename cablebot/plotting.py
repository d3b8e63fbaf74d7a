"""Figures: profiles like the paper's Figs. 10 to 12, and sweeps. Matplotlib is imported here only,
through ``matplotlib.figure`` (no pyplot, no display)."""

from __future__ import annotations

import numpy as np

from .kinematics import Profile

#: Figure size (inches) and resolution: 1920 x 1200 pixels.
_SIZE = (16, 10)
_DPI = 120
_BACKBONE = "#1a9641"   # green markers: backbone points
_CABLE_MARK = "#d7191c"  # red markers: cable holes
_CABLE_LINE = "#252525"  # the cable itself
_UNPULLED = "#9e9e9e"
#: One colour per cable, the first the paper's dark cable line.
_CABLE_COLOURS = [_CABLE_LINE, "#e66101", "#5e3c99", "#0571b0", "#ca0020", "#4dac26"]


def _figure():
    from matplotlib.figure import Figure
    return Figure(figsize=_SIZE, dpi=_DPI, layout="constrained")


def _unpulled(profile) -> bool:
    """A profile at zero pull (one cable), or with no cable pulled (several)."""
    pulls = getattr(profile, "pulls_mm", None)
    return not any(pulls.values()) if isinstance(pulls, dict) else profile.pull_mm == 0


def disk_circles(profile: Profile, radius: float, samples: int = 48) -> np.ndarray:
    """Rim of every disk, (n+1, samples + 1, 3) mm: circles of ``radius`` about each centre."""
    t = np.linspace(0, 2 * np.pi, samples + 1)
    ring = np.stack([np.cos(t), np.sin(t)], axis=1)  # (S, 2)
    u, v = profile.frames[:, :, 0], profile.frames[:, :, 1]  # (n+1, 3)
    return profile.points[:, None, :] + radius * (ring[None, :, :1] * u[:, None] + ring[None, :, 1:] * v[:, None])


def _equal_3d(ax, points: np.ndarray) -> None:
    low, high = points.min(axis=0), points.max(axis=0)
    centre, half = (low + high) / 2, max(float((high - low).max()) / 2, 1.0)
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(max(centre[2] - half, points[:, 2].min() - 5), centre[2] + half)
    span = np.ptp(np.array([ax.get_xlim(), ax.get_ylim(), ax.get_zlim()]), axis=1)
    ax.set_box_aspect(np.maximum(span, 1e-9))


def _draw(ax, profile: Profile, radius: float, colour: str, label: str, faded: bool, projection=None,
          dashed: bool = False) -> None:
    """One profile: backbone, disks, cable, markers. ``projection`` picks two axes (2D) or None (3D);
    ``dashed`` draws the backbone and cable dashed, without disks (an overlaid second model)."""
    alpha = 0.45 if faded else 1.0
    style = "--" if dashed else "-"
    pick = (lambda p: (p[..., 0], p[..., 1], p[..., 2])) if projection is None else \
        (lambda p: (p[..., projection[0]], p[..., projection[1]]))
    ax.plot(*pick(profile.points), color=colour, lw=2.2, alpha=alpha, label=label, ls=style)
    for rim in disk_circles(profile, radius) if not dashed else ():
        ax.plot(*pick(rim), color=colour, lw=0.8, alpha=0.7 * alpha)
    holes = profile.holes if isinstance(profile.holes, dict) else {"cable": profile.holes}
    mark = dict(s=18 if projection is None else 14, alpha=alpha, depthshade=False) if projection is None else \
        dict(s=14, alpha=alpha, zorder=3)
    for k, points in enumerate(holes.values()):
        ax.plot(*pick(points), color=_CABLE_COLOURS[k % len(_CABLE_COLOURS)], lw=1.3, alpha=alpha, ls=style)
        ax.scatter(*pick(points), color=_CABLE_MARK, edgecolors="none", **mark)
    ax.scatter(*pick(profile.points), color=_BACKBONE, edgecolors="none", **mark)


def profiles_figure(profiles: list[Profile], title: str, path, disk_radius: float | None = None,
                    markers: list[np.ndarray] | None = None, marker_label: str = "measured",
                    labels: list[str] | None = None, overlay: list | None = None) -> None:
    """Write a PNG: the unpulled robot and every profile in one 3D view with equal axes, and the
    x-z, y-z and x-y projections beside it. A profile at zero pull is drawn faded as the
    unpulled robot. ``markers[i]`` (k, 3), if given, are points drawn over profile i (black
    crosses). ``labels[i]`` replaces the legend text "pull P mm". ``overlay[i]``, if given, is a
    second shape of profile i (the elastic rod), drawn dashed in the same colour. ``path`` is a
    file name or a binary file object."""
    from matplotlib import colormaps
    from matplotlib.lines import Line2D

    robot = profiles[0].robot
    radius = disk_radius or robot.disk_radius or 1.25 * robot.a
    fig = _figure()
    grid = fig.add_gridspec(2, 3, width_ratios=[2.2, 1, 1])
    ax3 = fig.add_subplot(grid[:, 0], projection="3d")
    views = [(0, 2, "x (mm)", "z (mm)", "x-z"), (1, 2, "y (mm)", "z (mm)", "y-z"), (0, 1, "x (mm)", "y (mm)", "x-y")]
    axes2 = [fig.add_subplot(grid[0, 1]), fig.add_subplot(grid[0, 2]), fig.add_subplot(grid[1, 1:])]
    unpulled = [_unpulled(p) for p in profiles]
    colours = colormaps["viridis"](np.linspace(0.1, 0.8, max(unpulled.count(False), 1)))
    styles = []
    for k, p in enumerate(profiles):
        text = labels[k] if labels else None
        if unpulled[k]:
            styles.append((_UNPULLED, text or "unpulled", True))
        else:
            styles.append((colours[unpulled[:k].count(False)], text or f"pull {p.pull_mm:g} mm", False))
    for k, (p, (colour, label, faded)) in enumerate(zip(profiles, styles, strict=True)):
        _draw(ax3, p, radius, colour, label, faded)
        for ax, (i, j, *_rest) in zip(axes2, views, strict=True):
            _draw(ax, p, radius, colour, label, faded, projection=(i, j))
        if overlay is not None and not faded:
            _draw(ax3, overlay[k], radius, colour, label, faded, dashed=True)
            for ax, (i, j, *_rest) in zip(axes2, views, strict=True):
                _draw(ax, overlay[k], radius, colour, label, faded, projection=(i, j), dashed=True)
        if markers is not None and len(markers[k]):
            m = markers[k]
            ax3.scatter(m[:, 0], m[:, 1], m[:, 2], marker="x", color="black", s=40, depthshade=False)
            for ax, (i, j, *_rest) in zip(axes2, views, strict=True):
                ax.scatter(m[:, i], m[:, j], marker="x", color="black", s=30, zorder=4)
    everything = np.concatenate([np.concatenate([p.points, disk_circles(p, radius).reshape(-1, 3)])
                                 for p in profiles])
    _equal_3d(ax3, everything)
    ax3.set_xlabel("x (mm)")
    ax3.set_ylabel("y (mm)")
    ax3.set_zlabel("z (mm)")
    ax3.view_init(elev=18, azim=-60)
    ax3.set_title(title)
    for ax, (_i, _j, xl, yl, name) in zip(axes2, views, strict=True):
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.set_aspect("equal", adjustable="box")
        ax.set_title(f"{name} projection", fontsize=10)
        ax.grid(True, lw=0.3, alpha=0.5)
    handles = [Line2D([], [], color=c, lw=2.2, alpha=0.45 if f else 1.0, label=lab) for c, lab, f in styles]
    handles += [Line2D([], [], color=_BACKBONE, marker="o", ls="none", label="backbone points"),
                Line2D([], [], color=_CABLE_MARK, marker="o", ls="none", label="cable holes")]
    names = list(profiles[0].holes) if isinstance(profiles[0].holes, dict) else ["cable"]
    handles += [Line2D([], [], color=_CABLE_COLOURS[k % len(_CABLE_COLOURS)], lw=1.3,
                       label="cable" if names == ["cable"] else f"cable {name}") for k, name in enumerate(names)]
    if markers is not None:
        handles.append(Line2D([], [], color="black", marker="x", ls="none", label=marker_label))
    if overlay is not None:
        handles += [Line2D([], [], color="black", lw=2.2, label="kinematic model"),
                    Line2D([], [], color="black", lw=2.2, ls="--", label="elastic rod (dashed)")]
    ax3.legend(handles=handles, loc="upper left", fontsize=10)
    fig.savefig(path, format="png", metadata={"Software": None})


def sweep_figure(pulls_mm, tips, deflection_mm, L0: float, title: str, path) -> None:
    """Write a PNG: the tip's path in 3D (equal axes) and the tip deflection against the pull.
    pulls_mm (P,), tips (P, 3) mm, deflection_mm (P,); L0 draws the unpulled backbone."""
    fig = _figure()
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    ax3.plot(tips[:, 0], tips[:, 1], tips[:, 2], color=_CABLE_LINE, lw=1.8, label="tip path")
    ax3.scatter(*tips[0], color=_BACKBONE, s=30, depthshade=False, label=f"pull {pulls_mm[0]:g} mm")
    ax3.scatter(*tips[-1], color=_CABLE_MARK, s=30, depthshade=False, label=f"pull {pulls_mm[-1]:g} mm")
    base = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, L0]])
    ax3.plot(*base.T, color=_UNPULLED, lw=1, ls="--", label="unpulled backbone")
    _equal_3d(ax3, np.concatenate([tips, base]))
    ax3.set_xlabel("x (mm)")
    ax3.set_ylabel("y (mm)")
    ax3.set_zlabel("z (mm)")
    ax3.set_title(f"{title}: tip path")
    ax3.legend(loc="upper left")
    ax = fig.add_subplot(1, 2, 2)
    ax.plot(pulls_mm, deflection_mm, color=_BACKBONE, lw=2)
    ax.set_xlabel("pull (mm)")
    ax.set_ylabel("tip deflection (mm)")
    ax.set_title("tip deflection against pull")
    ax.grid(True, lw=0.3, alpha=0.5)
    fig.savefig(path, format="png", metadata={"Software": None})
