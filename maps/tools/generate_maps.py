#!/usr/bin/env python3
"""Writes the shipped maps (maps/*.json). The cluttered field's obstacles come from a fixed seed;
run from anywhere: python3 maps/tools/generate_maps.py. Only the JSON files are read by omniplan."""
import json
import math
import os
import random

HERE = os.path.dirname(os.path.abspath(__file__))
MAPS = os.path.dirname(HERE)
FOOTPRINT = 0.2  # maps/vehicles/paper_symmetric.json footprint_radius


def circle(c, r):
    return {"type": "circle", "center": list(c), "radius": r}


def box(lo, hi):
    return {"type": "box", "min": list(lo), "max": list(hi)}


def polygon(vertices):
    return {"type": "polygon", "vertices": [list(v) for v in vertices]}


def signed_distance(o, p):
    x, y = p
    if o["type"] == "circle":
        return math.hypot(x - o["center"][0], y - o["center"][1]) - o["radius"]
    if o["type"] == "box":
        cx = (o["min"][0] + o["max"][0]) / 2; cy = (o["min"][1] + o["max"][1]) / 2
        hx = (o["max"][0] - o["min"][0]) / 2; hy = (o["max"][1] - o["min"][1]) / 2
        qx = abs(x - cx) - hx; qy = abs(y - cy) - hy
        return math.hypot(max(qx, 0), max(qy, 0)) + min(max(qx, qy), 0)
    v = o["vertices"]; n = len(v); inside = -1e9; best = 1e9
    for i in range(n):
        ax, ay = v[i]; bx, by = v[(i + 1) % n]
        ex, ey = bx - ax, by - ay; L = math.hypot(ex, ey)
        inside = max(inside, (ey * (x - ax) - ex * (y - ay)) / L)
        s = max(0.0, min(1.0, ((x - ax) * ex + (y - ay) * ey) / (L * L)))
        best = min(best, math.hypot(x - ax - s * ex, y - ay - s * ey))
    return inside if inside <= 0 else best


def connected(m, margin, step=0.05):
    """Grid search: is the goal reachable from the start by footprint positions with clearance
    ≥ margin from every obstacle and wall?"""
    (x0, x1), (y0, y1) = m["bounds"]["x"], m["bounds"]["y"]
    nx, ny = int((x1 - x0) / step) + 1, int((y1 - y0) / step) + 1

    def free(i, j):
        p = (x0 + i * step, y0 + j * step)
        wall = min(p[0] - x0, x1 - p[0], p[1] - y0, y1 - p[1])
        d = min([wall] + [signed_distance(o, p) for o in m["obstacles"]])
        return d >= FOOTPRINT + margin

    def cell(p):
        return (round((p[0] - x0) / step), round((p[1] - y0) / step))

    start, goal = cell((m["start"]["x"], m["start"]["y"])), cell((m["goal"]["x"], m["goal"]["y"]))
    seen = {start}; frontier = [start]
    while frontier:
        i, j = frontier.pop()
        if (i, j) == goal:
            return True
        for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            q = (i + di, j + dj)
            if 0 <= q[0] < nx and 0 <= q[1] < ny and q not in seen and free(*q):
                seen.add(q); frontier.append(q)
    return False


def base(name, description, bounds, obstacles, start, goal, voltage, friction,
         position_tolerance=0.1, theta_tolerance=0.2):
    return {
        "name": name,
        "description": description,
        "vehicle": "vehicles/paper_symmetric.json",
        "bounds": {"x": bounds[0], "y": bounds[1]},
        "obstacles": obstacles,
        "start": {"x": start[0], "y": start[1], "theta": start[2], "v": [0, 0, 0]},
        "goal": {"x": goal[0], "y": goal[1], "theta": goal[2],
                 "position_tolerance": position_tolerance, "theta_tolerance": theta_tolerance,
                 "stop": True},
        "limits": {"voltage": voltage, "reaction_margin": 1.0, "friction": friction},
    }


def cluttered(seed=7, count=14):
    rng = random.Random(seed)
    bounds = ([0, 10], [-3, 3])
    start, goal = (0.6, 0.0, 0.0), (9.4, 0.0, 0.0)
    obstacles = []
    while len(obstacles) < count:
        c = (round(rng.uniform(1.6, 8.4), 2), round(rng.uniform(-2.4, 2.4), 2))
        kind = rng.choice(["circle", "box", "polygon"])
        if kind == "circle":
            o = circle(c, round(rng.uniform(0.25, 0.5), 2))
        elif kind == "box":
            w, h = rng.uniform(0.3, 0.9), rng.uniform(0.3, 0.9)
            o = box((round(c[0] - w / 2, 2), round(c[1] - h / 2, 2)),
                    (round(c[0] + w / 2, 2), round(c[1] + h / 2, 2)))
        else:
            r = rng.uniform(0.3, 0.55)
            angles = sorted(rng.uniform(0, 2 * math.pi) for _ in range(rng.randint(3, 6)))
            # Convex (points on a circle, in angle order) with no sliver: gaps below 150°.
            gaps = [(angles[(k + 1) % len(angles)] - angles[k]) % (2 * math.pi)
                    for k in range(len(angles))]
            if max(gaps) > math.radians(150):
                continue
            o = polygon([(round(c[0] + r * math.cos(a), 3), round(c[1] + r * math.sin(a), 3))
                         for a in angles])
        # Keep start and goal clear, keep obstacles apart so that passages stay passable.
        if min(signed_distance(o, start[:2]), signed_distance(o, goal[:2])) < 0.8:
            continue
        if any(signed_distance(o, q_center(q)) < 0.9 for q in obstacles):
            continue
        obstacles.append(o)
    m = base("cluttered", "A cluttered field: 14 random circles, boxes and convex polygons "
             "(seed 7, maps/tools/generate_maps.py); many homotopy classes, friction mu = 1.",
             bounds, obstacles, start, goal, 44, 1.0)
    assert connected(m, 0.05)
    return m


def q_center(o):
    if o["type"] == "circle":
        return tuple(o["center"])
    if o["type"] == "box":
        return ((o["min"][0] + o["max"][0]) / 2, (o["min"][1] + o["max"][1]) / 2)
    v = o["vertices"]
    return (sum(p[0] for p in v) / len(v), sum(p[1] for p in v) / len(v))


def maps():
    pi = math.pi
    yield base("open_field", "Open field, no obstacles: a pure minimum-time move with a quarter "
               "turn of heading; the reaction limit shapes the acceleration and braking.",
               ([0, 10], [-3, 3]), [], (1.0, 0.0, 0.0), (9.0, 0.0, round(pi / 2, 6)), 40, None)
    yield base("pillar", "One round pillar between start and goal: the path must bend around it "
               "at speed.", ([0, 10], [-3, 3]), [circle((5.0, 0.0), 0.8)],
               (1.0, 0.0, 0.0), (9.0, 0.0, 0.0), 40, None)
    yield base("slalom", "Slalom (the default map of omniplan plan): a pillar, a wall from below, "
               "a triangle and a wall from above force an S-shaped path.",
               ([0, 12], [-3, 3]),
               [circle((3.0, 0.5), 0.4), box((5.0, -3.0), (5.5, 0.5)),
                polygon([(7.0, 1.0), (8.0, 1.0), (7.5, 2.0)]), box((8.5, -0.5), (9.0, 3.0))],
               (0.5, 0.0, 0.0), (11.0, 0.0, 0.0), 40, None)
    yield base("corridor", "A narrow corridor (0.8 m wide for a 0.4 m footprint, 4 m long) between "
               "diagonally placed start and goal: a narrow passage for the sampler, friction mu = 1.",
               ([0, 10], [-2.5, 2.5]), [box((3.0, 0.4), (7.0, 2.5)), box((3.0, -2.5), (7.0, -0.4))],
               (0.6, -1.5, 0.0), (9.4, 1.5, 0.0), 36, 1.0)
    yield cluttered()
    yield base("hairpin", "Hairpin: out along the lower lane, a U-turn round the end of a 6 m wall, "
               "back along the upper lane, arriving turned round; the turn runs near the reaction "
               "and friction limits (mu = 1).",
               ([0, 8], [-2.2, 2.2]), [box((0.0, -0.3), (6.0, 0.3))],
               (0.8, -1.2, 0.0), (0.8, 1.2, round(pi, 6)), 48, 1.0)
    yield from task_maps()


def waypoint(x, y, **keys):
    return dict({"x": x, "y": y}, **keys)


def task_maps():
    """The maps with waypoints, heading rules and motion limits (docs/formats.md §2.3)."""
    pi = math.pi
    m = base("warehouse", "Warehouse round: from the dock to three stations in turn, stopping at "
             "each facing its shelf, then back to the dock; speed capped at 1 m/s near people.",
             ([0, 12], [0, 8]),
             [box((2.0, 6.0), (4.0, 8.0)), box((11.0, 2.5), (12.0, 5.5)),
              box((6.0, 0.0), (8.0, 1.0)), box((5.0, 3.2), (6.5, 4.6))],
             (1.0, 1.5, 0.0), (1.0, 3.5, round(pi, 6)), 40, None)
    m["waypoints"] = [waypoint(3.0, 5.3, theta=round(pi / 2, 6), stop=True),
                      waypoint(10.3, 4.0, theta=0.0, stop=True),
                      waypoint(7.0, 1.7, theta=round(-pi / 2, 6), stop=True)]
    m["limits"]["max_speed"] = 1.0
    yield m
    gates = [(3.0, 0.8), (6.0, -0.8), (9.0, 0.8), (12.0, -0.8)]
    posts = []
    for x, y in gates:  # a 0.9 m gap: 0.25 m free each side of the footprint
        posts += [box((x - 0.1, y + 0.45), (x + 0.1, 3.0)), box((x - 0.1, -3.0), (x + 0.1, y - 0.45))]
    m = base("gate_run", "Gate run: through four staggered gates without stopping, the yaw rate "
             "capped at 1.5 rad/s (a payload that must not spin).",
             ([0, 15], [-3, 3]), posts, (1.0, 0.0, 0.0), (14.0, 0.0, 0.0), 40, None)
    m["waypoints"] = [waypoint(x, y, position_tolerance=0.2) for x, y in gates]
    m["limits"]["max_yaw_rate"] = 1.5
    yield m
    m = base("orbit", "Orbit: three quarters round a target post, by two waypoints, the camera (the "
             "platform axis) kept within 0.2 rad of the target all the way.",
             ([-5, 5], [-5, 5]), [circle((0.0, 0.0), 0.5)],
             (3.0, 0.0, round(pi, 6)), (0.0, -3.0, round(pi / 2, 6)), 40, None)
    m["waypoints"] = [waypoint(0.0, 3.0, position_tolerance=0.2),
                      waypoint(-3.0, 0.0, position_tolerance=0.2)]
    m["heading"] = {"point_at": [0.0, 0.0], "tolerance": 0.2}
    yield m


def dump(m):
    """JSON with every point on one line."""
    text = json.dumps(m, indent=2)
    # Collapse short numeric arrays ([x, y], [v1, v2, v3]) onto one line.
    import re
    return re.sub(r"\[\s+([-0-9.e]+(?:,\s+[-0-9.e]+)*)\s+\]",
                  lambda g: "[" + ", ".join(s.strip() for s in g.group(1).split(",")) + "]", text) + "\n"


ROBUST_UNCERTAINTY = {"mass": 0.1, "com_height": 0.02, "com_offset": 0.01, "motor_c1": 0.05}


def robust_variant(m):
    """maps/robust/<name>.json: the same problem for every vehicle of the box (docs/robust.md)."""
    r = dict(m)
    r["name"] = m["name"] + "_robust"
    r["description"] = ("Robust variant of " + m["name"] + ".json (docs/robust.md): the same problem "
                        "for every vehicle within 10 % mass, 2 cm centre-of-mass height, a 1 cm "
                        "disk of centre-of-mass positions and 5 % motor torque constant. " +
                        m["description"])
    r["vehicle"] = "../" + m["vehicle"]
    r["uncertainty"] = dict(ROBUST_UNCERTAINTY)
    return r


if __name__ == "__main__":
    for m in maps():
        with open(os.path.join(MAPS, m["name"] + ".json"), "w") as f:
            f.write(dump(m))
        print(m["name"], len(m["obstacles"]), "obstacles")
    for name in sorted(os.listdir(MAPS)):
        if name.endswith(".json"):
            with open(os.path.join(MAPS, name)) as f:
                m = json.load(f)
            with open(os.path.join(MAPS, "robust", name), "w") as f:
                f.write(dump(robust_variant(m)))
