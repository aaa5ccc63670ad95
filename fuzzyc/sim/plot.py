"""Figures like the paper's: the world and the trajectory (Figs. 6, 8b, 11, 14), control surfaces (Fig. 2)."""

from __future__ import annotations

import numpy as np

from . import robot as kh


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _shape(ax, o, offset=None, **style):
    from matplotlib.patches import Circle, Polygon
    if o.kind == "circle":
        c = np.asarray(o.center) if offset is None else offset
        ax.add_patch(Circle(c, o.radius, **style))
    else:
        pts = np.asarray(o.points)
        if offset is not None:
            pts = pts - o.reference + offset
        ax.add_patch(Polygon(pts, closed=True, **style))


def world_figure(run, out_png: str, robot: int = 0, title: str | None = None) -> None:
    """The arena, known (grey) and unknown (orange) obstacles, moving obstacles' paths, the plan and
    the robot's trajectory with its body drawn every second."""
    plt = _pyplot()
    from matplotlib.patches import Circle
    sc = run.scenario
    w = sc.world
    fig, ax = plt.subplots(figsize=(8, 8 * w.height / w.width + 0.6))
    ax.plot([0, w.width, w.width, 0, 0], [0, 0, w.height, w.height, 0], "k-", lw=2)
    for o in w.obstacles:
        if o.movable:
            continue
        _shape(ax, o, facecolor="0.6" if o.known else "#f4a460", edgecolor="k",
               hatch=None if o.known else "//", label=None)
    traj = np.array([p[robot] for p in run.trajectory]) if run.trajectory else sc.start[None]
    obs = np.array([T[robot] for T in run.obstacles]) if run.obstacles else None
    for j, o in enumerate(w.movable):
        if o.motion is not None:
            wp = o.motion._pts
            ax.plot(wp[:, 0], wp[:, 1], ":", color="tab:red", lw=1)
            if obs is not None:
                ax.plot(obs[:, j, 0], obs[:, j, 1], "-", color="tab:red", lw=0.8, alpha=0.5)
        start = o.reference
        _shape(ax, o, start, facecolor="none", edgecolor="tab:red" if o.motion else "tab:green", ls="--")
        if obs is not None and run.batch.active[robot, j]:
            _shape(ax, o, run.batch.T[robot, j], facecolor="#ffb0b0" if o.motion else "#b0e0b0",
                   edgecolor="k", alpha=0.8)
    task = run.task
    if hasattr(task, "initial_path"):
        p = np.array(task.initial_path)
        ax.plot(p[:, 0], p[:, 1], "--", color="tab:blue", lw=1, label="planned path")
        ax.plot(p[1:-1, 0], p[1:-1, 1], "s", color="tab:blue", ms=5, label="subgoals")
        if task.replan_count[robot]:
            q = np.array(task.paths[robot])
            ax.plot(q[:, 0], q[:, 1], "--", color="tab:purple", lw=1, label="last plan")
        ax.plot(*task.goal, "*", color="tab:blue", ms=14, label="goal")
    ax.plot(traj[:, 0], traj[:, 1], "-", color="k", lw=1.2, label="trajectory")
    every = max(1, int(round(1.0 / sc.control_period)))
    every *= max(1, int(len(traj) * sc.control_period // 150) + 1)     # long runs: every 2 s, 3 s ...
    for p in traj[::every]:
        ax.add_patch(Circle(p[:2], kh.RADIUS, facecolor="none", edgecolor="0.3", lw=0.4))
        ax.plot([p[0], p[0] + kh.RADIUS * np.cos(p[2])], [p[1], p[1] + kh.RADIUS * np.sin(p[2])], "-",
                color="0.3", lw=0.4)
    ax.plot(*sc.start[:2], "o", color="tab:green", ms=6, label="start")
    if hasattr(task, "log"):
        style = {"grasp": ("^", "tab:green"), "drop": ("v", "tab:orange"), "reject": ("x", "tab:red"),
                 "known": ("x", "tab:purple")}
        labels = {"reject": "too big: left", "known": "put down before: left"}
        cycle = 0
        for e in task.log[robot]:
            if e["event"] not in style or (e["event"] == "reject" and not e.get("object")):
                continue
            k = min(int(round(e["t"] / sc.control_period)) - 1, len(traj) - 1)
            marker, color = style[e["event"]]
            ax.plot(*traj[k, :2], marker, ms=10, mew=2, color=color, label=labels.get(e["event"], e["event"]))
            cycle += e["event"] == "grasp"
            what = (e.get("object") or "").split()[-1:] or [""]      # "octagon A" -> "A"
            text = f"{cycle}: {what[0]}" if e["event"] in ("grasp", "drop") else what[0]
            ax.annotate(f"{text}, {e['t']:.0f} s", traj[k, :2], xytext=(6, 6), textcoords="offset points",
                        fontsize=7, color=color)
    handles, labels = ax.get_legend_handles_labels()
    seen = {}
    for h, l in zip(handles, labels):
        seen.setdefault(l, h)
    ax.legend(seen.values(), seen.keys(), loc="upper left", fontsize=7, framealpha=0.8)
    ax.set_xlim(-10, w.width + 10)
    ax.set_ylim(-10, w.height + 10)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(title or f"{sc.name}: {sc.spec.get('description', '')}", fontsize=9)
    fig.tight_layout()
    fig.savefig(out_png, dpi=120)
    plt.close(fig)


def surfaces_figure(panels, xlabel, ylabel, zlabel, out_png) -> None:
    """One or more control surfaces side by side: panels of (X, Y, Z, title)."""
    plt = _pyplot()
    fig = plt.figure(figsize=(7 * len(panels), 5.5))
    for k, (X, Y, Z, title) in enumerate(panels):
        ax = fig.add_subplot(1, len(panels), k + 1, projection="3d")
        ax.plot_surface(X, Y, Z, cmap="viridis", linewidth=0, antialiased=True)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.set_zlabel(zlabel)
        ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(out_png, dpi=120)
    plt.close(fig)
