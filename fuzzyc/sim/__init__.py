"""fuzzyc.sim: a Khepera I simulator that runs the GENERATED controllers (issue 4).

    scenario (TOML) -> World + Batch (N robots) + task (navigation | exploration)
    every 50 ms:  IR sensors -> task inputs (d, a, SL85 .. SR85, mode) -> generated module eval_raw
                  -> task logic (subgoals, Replan, contact, grasp) -> wheel speeds -> 10 x 5 ms physics

| module | job |
|---|---|
| `geometry` | vectorised distances and ray casts (segments, circles), convex hull |
| `world` | arena, static and movable obstacles (scripted motion, graspable), TOML specs |
| `robot` | Khepera constants, IR sensor layout and response model, the logical inputs |
| `engine` | `Batch`: N robots stepped together, slip, encoders, odometry, collisions |
| `planner` | visibility graph over the known obstacles, inflated; Dijkstra |
| `controller` | the generated module through fuzzyc's own pipeline; physical <-> raw |
| `tasks` | the main programs of the paper's Figs. 12 and 14, and their metrics |
| `scenario` | TOML loading, `Run` |
| `plot` | world and trajectory figures, control surfaces |
| `commands` | `simulate` and `plot_surface` for the CLI |
"""
