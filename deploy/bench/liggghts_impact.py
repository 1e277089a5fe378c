#!/usr/bin/env python3
"""Peer benchmark: the Talus impact scene run in LIGGGHTS (Debian package liggghts 3.8).

    python3 deploy/bench/liggghts_impact.py DIR [--steps N] [--ranks 1,2] [--work WDIR]
                                                [--liggghts PATH] [--skin S] [--grain-types K]
                                                [--rolling epsd3|epsd2|off]

DIR holds what `talus-engine bench --export DIR` writes (grains.txt: `x y z r` per line;
scene.json). The script writes a LIGGGHTS input script and data file into WDIR (default
DIR/liggghts), runs `liggghts -in` serially and, for ranks > 1 when `mpirun` exists,
`mpirun --allow-run-as-root -np R liggghts -in`, and prints per run:

    peer=liggghts ranks=R particle_steps_per_s=X wall_s=Y grains=N steps=S contacts=C ...
        boulder_z=Z boulder_vz=VZ [m, m/s] ...

wall_s is LIGGGHTS's own "Loop time" of the timed run (setup, data reading and the one
warm-up step are excluded; `talus-engine bench` also runs one untimed step, so the boulder
state printed is at the same simulated time, (1 + N) dt, in every code);
particle_steps_per_s = (grains + 1 boulder) * steps / wall_s. pair_s / neigh_s are LIGGGHTS's
own split of that loop time (force computation vs neighbour-list builds).

Neighbour lists: `neighbor SKIN bin`. LIGGGHTS (like LAMMPS) sizes its bins and its stencil by
the LARGEST pair cut-off, here boulder-grain (R + r_max + skin), so every grain scans a
stencil of ~2R radius at each rebuild: with a big boulder the rebuilds are much dearer than
in a monodisperse bed. `neighbor ... multi`, which would size stencils per type pair, finds
no granular contact at all in the packaged 3.8 (checked), so it is not offered. The skin
(default 0.05 m, the top of the 0.01-0.05 m range) trades rebuild frequency against list
length; pass --skin to study it.

Model mapping (MODEL.md section 2 vs LIGGGHTS 3.8):
  * pair_style gran model hooke/stiffness tangential history rolling_friction epsd3:
    linear normal spring, incremental tangential spring capped at mu F_n, incremental
    elastic-plastic rolling torque capped at rmu reff F_n.
  * hooke/stiffness takes a CONSTANT k_n, k_t per atom-type pair. Types: 1..K grain radius
    classes (K equal-width bins of the radius range, --grain-types, default 16; r_c = the
    class's mean radius), K+1 the boulder (R), K+2 the walls. Per pair, MODEL.md's formulas
    at those radii:
        grain-grain   k_n = 2 E r_c r_d/(r_c + r_d)    (within +-3 % of the contact's own)
        grain-boulder k_n = 2 E r_c R/(r_c + R)
        X-wall        k_n = E r_X (r_X = r_c or R), MODEL.md's wall rule
    and k_t = alpha k_n everywhere.
  * rolling: epsd3 has k_r = c k_n rmu^2 reff^2 (c one global number) and the cap
    rmu reff F_n; rmu per type pair = eta min(r_i, r_j)/reff, so the cap is MODEL.md's
    eta min(r_A, r_B) F_n, and k_r = c k_n (eta min r)^2. MODEL.md's is k_b = beta alpha k_n
    r_A r_B, so c = beta alpha/eta^2 (0.012) for equal radii; c is set so that the bed's
    grain-grain contacts at the start have MODEL.md's total k_b (about 0.0145 for the
    reference bed; per contact k_r/k_b = (c/0.012) min/max r, 0.6..1.2). Boulder-grain
    contacts, with r_A r_B/min^2 = R/r of about 6, get a k_r about 5x softer than MODEL.md's
    (about 1 % on the boulder's rebound, measured in Yade with a 6x softer boulder). The
    earlier epsd2 mapping had k_r = k_t reff^2, 25x MODEL.md's for equal spheres: the bed
    rebounded like a spring and the boulder left at +7.6 m/s after 1000 steps against
    Talus's +2.2 m/s.
  * cost: hooke/stiffness + history + epsd3 is not in the packaged build's whitelist of
    compiled model combinations, so LIGGGHTS warns and runs its generic, unoptimised contact
    code ("increasing runtime by up to 20%"); the old epsd2 combination is whitelisted.
    --rolling epsd2 runs that one (25x stiffer rolling, another trajectory) to measure what
    the generic code costs. --rolling off: no rolling model (hooke/stiffness tangential
    history alone, whitelisted): the law without moments that Talus (bench --no-moments) and
    Yade (--no-moments) run alike, the one this mapping carries exactly (deploy/bench/README.md).
  * cgs units: LIGGGHTS's SI units refuse c < 1 ("rollingStiffness >= 1 required for SI
    units"); in cgs there is no such check, and its unit constants are 1 as in SI, so the run
    is the SI run scaled (lengths x 100, masses x 1000; checked: the same trajectory to the
    printed digits). Output is converted back to m and m/s.
  * no twisting moment: no LIGGGHTS 3.8 rolling model has a usable one (epsd/epsd2/epsd3
    drop the normal part of the relative spin; luding's `torsion on` runs, but its source
    writes the torsion torque over the rolling one, in the same history slots, and reads the
    edinburgh normal model's history). MODEL.md's k_tw = k_b, cap eta min(r) F_n, is the
    remaining difference: in Yade, dropping it lowers the boulder's v_z after 1000 steps by
    27 % (2.19 -> 1.60 m/s), and this mapping then agrees with that Yade run within 2 %
    (peers.sh --twist-ref).
  * no damping at all: gamman = gammat = 0, coefficientRollingViscousDamping = 0 and
    tangential_damping off; fix nve/sphere only (as MODEL.md's impact runs).
  * mu = tan(phi) for every pair.
  * walls: fix wall/gran primitive planes z=0, x=0, x=L, y=0, y=W with the same normal and
    tangential model and no rolling model (MODEL.md: walls carry no moments).
  * history kinematics: LIGGGHTS projects the shear displacement onto the new tangent plane
    (MODEL.md rotates it) and keeps the rolling torque in the global frame.
"""
import argparse
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time

WARMUP_STEPS = 1  # as `talus-engine bench` (one untimed step): same simulated time at the end


def die(msg):
    sys.stderr.write("liggghts_impact.py: error: %s\n" % msg)
    sys.exit(2)


def load(directory):
    scene_path = os.path.join(directory, "scene.json")
    grains_path = os.path.join(directory, "grains.txt")
    for p in (scene_path, grains_path):
        if not os.path.isfile(p):
            die("missing %s (write it with: talus-engine bench --export DIR)" % p)
    with open(scene_path) as f:
        scene = json.load(f)
    grains = []
    with open(grains_path) as f:
        for n, line in enumerate(f, 1):
            parts = line.split()
            if not parts or parts[0].startswith("#"):
                continue
            if len(parts) != 4:
                die("%s:%d: expected 'x y z r', got %r" % (grains_path, n, line.strip()))
            grains.append(tuple(float(v) for v in parts))
    if not grains:
        die("%s holds no grain" % grains_path)
    return scene, grains


def matrix(name, values):
    """fix property/global line for a symmetric n x n per-type-pair table (row-major)."""
    n = len(values)
    flat = " ".join("%.10g" % values[i][j] for i in range(n) for j in range(n))
    return "fix %s all property/global %s peratomtypepair %d %s" % (name, name, n, flat)


def grain_classes(radii, k):
    """Type (0-based) of every grain and the mean radius of each class: k equal-width bins of
    the radius range (the reference bed's radii are uniform, so the classes are equally full)."""
    lo, hi = min(radii), max(radii)
    k = max(1, min(k, len(radii)))
    width = (hi - lo) / k if hi > lo else 1.0
    cls = [min(k - 1, int((r - lo) / width)) for r in radii]
    sums, counts = [0.0] * k, [0] * k
    for c, r in zip(cls, radii):
        sums[c] += r
        counts[c] += 1
    # an empty bin keeps its centre (it is then never used)
    rep = [sums[c] / counts[c] if counts[c] else lo + (c + 0.5) * width for c in range(k)]
    return cls, rep


def grain_contacts(grains):
    """Touching grain pairs (u_n > 0) of the exported bed, by a cell grid: (r_i, r_j) each."""
    rmax = max(g[3] for g in grains)
    cell = 2.0 * rmax
    grid = {}
    for n, (x, y, z, _) in enumerate(grains):
        grid.setdefault((int(x // cell), int(y // cell), int(z // cell)), []).append(n)
    half = [(a, b, c) for a in (-1, 0, 1) for b in (-1, 0, 1) for c in (-1, 0, 1)
            if (a, b, c) > (0, 0, 0)]
    pairs = []
    for key, members in grid.items():
        for ii, i in enumerate(members):
            xi, yi, zi, ri = grains[i]
            cand = members[ii + 1:]
            for d in half:
                cand = cand + grid.get((key[0] + d[0], key[1] + d[1], key[2] + d[2]), [])
            for j in cand:
                xj, yj, zj, rj = grains[j]
                s = ri + rj
                if (xi - xj) ** 2 + (yi - yj) ** 2 + (zi - zj) ** 2 < s * s:
                    pairs.append((ri, rj))
    return pairs


# SI -> cgs. The run is in LIGGGHTS's cgs units because its SI units refuse a rolling
# stiffness factor below 1 (global_properties.cpp: "rollingStiffness >= 1 required for SI
# units"); MODEL.md's rolling stiffness needs about 0.013. cgs has no such check and all of
# LIGGGHTS's unit constants are 1 in it, as in SI: the run is the same run, scaled.
CM, G = 100.0, 1000.0  # cm per m, g per kg


def write_inputs(scene, grains, steps, work, skin, grain_types, rolling="epsd3"):
    os.makedirs(work, exist_ok=True)
    b = scene["boulder"]
    E = float(scene["normal_modulus"])
    alpha = float(scene["stiffness_ratio"])
    mu = math.tan(math.radians(float(scene["friction_deg"])))
    beta = float(scene["rolling_stiffness"])
    eta = float(scene["rolling_limit"])
    rho = float(scene["density"])
    g = float(scene["gravity"])
    dt = float(scene["dt"])
    L, W, H = float(scene["length"]), float(scene["width"]), float(scene["height"])
    R = float(b["radius"])
    radii = [r for (_, _, _, r) in grains]
    rmax = max(radii)

    # types (1-based in LIGGGHTS): 1..K grain radius classes, K+1 boulder, K+2 walls
    cls, rep = grain_classes(radii, grain_types)
    K = len(rep)
    NT = K + 2
    rad = rep + [R, None]  # the wall has no radius: k_n = E r of the body (MODEL.md 2)

    def kn(i, j):
        ri, rj = rad[i], rad[j]
        if ri is None and rj is None:
            return E * rep[0]  # wall-wall: never used
        if ri is None or rj is None:
            return E * (rj if ri is None else ri)
        return 2.0 * E * ri * rj / (ri + rj)

    def rmu(i, j):
        # epsd3's cap is rmu reff F_n: rmu = eta min(r_i, r_j) / reff gives MODEL.md's
        # eta min(r_A, r_B) F_n at the class radii (walls: no rolling model, never used)
        ri, rj = rad[i], rad[j]
        if ri is None or rj is None:
            return 0.0
        return eta * min(ri, rj) * (ri + rj) / (ri * rj)

    KN = [[kn(i, j) for j in range(NT)] for i in range(NT)]
    KT = [[alpha * KN[i][j] for j in range(NT)] for i in range(NT)]
    ZERO = [[0.0] * NT for _ in range(NT)]
    MU = [[mu] * NT for _ in range(NT)]
    RMU = [[rmu(i, j) for j in range(NT)] for i in range(NT)]

    # epsd3: k_r = c k_n rmu^2 reff^2 = c k_n (eta min r)^2 with ONE global c; MODEL.md:
    # k_b = beta alpha k_n r_A r_B. c is chosen so that the bed's grain-grain contacts (at the
    # start) carry the same total rolling stiffness; equal radii would give c = beta alpha/eta^2.
    pairs = grain_contacts(grains)
    if pairs:
        def kn_true(ri, rj):
            return 2.0 * E * ri * rj / (ri + rj)
        num = sum(kn_true(ri, rj) * ri * rj for ri, rj in pairs)
        den = sum(kn_true(ri, rj) * min(ri, rj) ** 2 for ri, rj in pairs)
        c_roll = beta * alpha / eta ** 2 * num / den
    else:
        c_roll = beta * alpha / eta ** 2

    def si_matrix(name, values, scale):
        return matrix(name, [[v * scale for v in row] for row in values])

    margin = 2.0 * rmax
    zhi = 3.0 * max(H, float(b["z"]) + R) + 2.0
    data = os.path.join(work, "impact.data")
    with open(data, "w") as f:
        f.write("Talus impact scene for LIGGGHTS, cgs units (generated by liggghts_impact.py)\n\n")
        f.write("%d atoms\n%d atom types\n\n" % (len(grains) + 1, NT))
        f.write("%.10g %.10g xlo xhi\n" % (-margin * CM, (L + margin) * CM))
        f.write("%.10g %.10g ylo yhi\n" % (-margin * CM, (W + margin) * CM))
        f.write("%.10g %.10g zlo zhi\n\n" % (-margin * CM, zhi * CM))
        f.write("Atoms\n\n")  # atom_style sphere: id type diameter density x y z
        dens = rho * G / CM ** 3
        for n, ((x, y, z, r), c) in enumerate(zip(grains, cls), 1):
            f.write("%d %d %.10g %.10g %.10g %.10g %.10g\n"
                    % (n, c + 1, 2 * r * CM, dens, x * CM, y * CM, z * CM))
        f.write("%d %d %.10g %.10g %.10g %.10g %.10g\n"
                % (len(grains) + 1, K + 1, 2 * R * CM, dens, float(b["x"]) * CM,
                   float(b["y"]) * CM, float(b["z"]) * CM))

    # fix wall/gran: models first, then the wall primitive, then the model keywords
    wall_model = "model hooke/stiffness tangential history"
    wall_opts = "tangential_damping off"
    wt = K + 2
    lines = [
        "# generated by deploy/bench/liggghts_impact.py -- see its docstring for the model map",
        "# cgs units: lengths in cm, masses in g; SI values x %g (length), x %g (mass)" % (CM, G),
        "# grain classes (type: mean radius [m]): %s; boulder type %d, walls type %d"
        % (", ".join("%d: %.4f" % (c + 1, rep[c]) for c in range(K)), K + 1, K + 2),
        "# rolling: %s; epsd3's stiffness factor c = %.6g (beta alpha / eta^2 = %.6g)"
        % (rolling, c_roll, beta * alpha / eta ** 2),
    ]
    roll = [] if rolling == "off" else [
        matrix("coefficientRollingFriction", RMU),
        matrix("coefficientRollingViscousDamping", ZERO),
        "fix rollingStiffness all property/global rollingStiffness scalar %.10g" % c_roll,
    ]
    lines += [
        "units cgs",
        "atom_style sphere",
        "atom_modify map array",
        "boundary f f f",
        "newton off",
        "communicate single vel yes",
        "processors * * 1",
        "read_data %s" % data,
        "neighbor %.6g bin" % (skin * CM),
        "neigh_modify delay 0",
        si_matrix("kn", KN, G),  # N/m -> dyn/cm
        si_matrix("kt", KT, G),
        matrix("gamman", ZERO),
        matrix("gammat", ZERO),
        matrix("coefficientFriction", MU),
    ] + roll + [
        "pair_style gran model hooke/stiffness tangential history %s"
        "tangential_damping off" % ("" if rolling == "off" else "rolling_friction %s " % rolling),
        "pair_coeff * *",
        "timestep %.10g" % dt,
        "fix gravi all gravity %.10g vector 0.0 0.0 -1.0" % (g * CM),
        "fix wz0 all wall/gran %s primitive type %d zplane 0.0 %s" % (wall_model, wt, wall_opts),
        "fix wx0 all wall/gran %s primitive type %d xplane 0.0 %s" % (wall_model, wt, wall_opts),
        "fix wx1 all wall/gran %s primitive type %d xplane %.10g %s"
        % (wall_model, wt, L * CM, wall_opts),
        "fix wy0 all wall/gran %s primitive type %d yplane 0.0 %s" % (wall_model, wt, wall_opts),
        "fix wy1 all wall/gran %s primitive type %d yplane %.10g %s"
        % (wall_model, wt, W * CM, wall_opts),
        "group boulder type %d" % (K + 1),
        "velocity boulder set %.10g %.10g %.10g units box"
        % (float(b.get("vx", 0.0)) * CM, float(b.get("vy", 0.0)) * CM, float(b["vz"]) * CM),
        "fix integr all nve/sphere",
        "compute cont all contact/atom",
        "compute ncont all reduce sum c_cont",
        "compute bcont boulder reduce sum c_cont",
        "variable bz equal xcm(boulder,z)/%g" % CM,   # back to m, m/s
        "variable bvz equal vcm(boulder,z)/%g" % CM,
        "thermo_style custom step atoms ke c_ncont c_bcont v_bz v_bvz",
        "thermo_modify lost ignore norm no",
        "thermo %d" % max(1, steps),
        "run %d" % WARMUP_STEPS,
        "run %d" % steps,
    ]
    script = os.path.join(work, "impact.in")
    with open(script, "w") as f:
        f.write("\n".join(lines) + "\n")
    return script


LOOP_RE = re.compile(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")
TIME_RE = re.compile(r"^(Pair|Neigh)\s+time \(%\) = ([0-9.eE+-]+)")


def parse(out):
    """Loop time, procs, steps and atoms of the LAST run, its pair/neigh split, and the
    last thermo row printed before it (step atoms ke ncont bcont bz bvz)."""
    lines = out.splitlines()
    idx = [k for k, line in enumerate(lines) if LOOP_RE.search(line)]
    if len(idx) < 2:  # warm-up run + timed run
        return None
    k = idx[-1]
    wall_s, procs, nsteps, natoms = LOOP_RE.search(lines[k]).groups()
    thermo = None
    for prev in reversed(lines[idx[-2] + 1:k]):
        parts = prev.split()
        if len(parts) == 7 and parts[0].isdigit():
            thermo = parts
            break
    split = {}
    for line in lines[k + 1:]:
        m = TIME_RE.match(line)
        if m:
            split[m.group(1)] = float(m.group(2))
    return float(wall_s), int(procs), int(nsteps), int(natoms), thermo, split


def run_one(exe, script, ranks, work, ngrains, mpirun, rolling):
    cmd = [exe, "-in", script, "-log", os.path.join(work, "log.r%d" % ranks), "-nocite"]
    if ranks > 1:
        cmd = [mpirun, "--allow-run-as-root", "--oversubscribe", "-np", str(ranks)] + cmd
    env = dict(os.environ, OMP_NUM_THREADS="1")
    t0 = time.perf_counter()
    p = subprocess.run(cmd, cwd=work, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       universal_newlines=True, env=env)
    total = time.perf_counter() - t0
    with open(os.path.join(work, "screen.r%d" % ranks), "w") as f:
        f.write(p.stdout)
    res = parse(p.stdout)
    if p.returncode != 0 or res is None:
        tail = "\n".join(p.stdout.splitlines()[-15:])
        sys.stderr.write("liggghts_impact.py: run with %d rank(s) failed (exit %d):\n%s\n"
                         % (ranks, p.returncode, tail))
        return False
    wall_s, procs, nsteps, natoms, thermo, split = res
    if thermo is None:
        sys.stderr.write("liggghts_impact.py: no thermo row found in %s\n"
                         % os.path.join(work, "screen.r%d" % ranks))
        return False
    _, atoms, ke, ncont, bcont, bz, bvz = thermo
    if not all(math.isfinite(float(v)) for v in (ke, bz, bvz)):
        sys.stderr.write("liggghts_impact.py: non-finite state after the run (unstable)\n")
        return False
    # contact/atom counts each particle-particle contact on both atoms; walls not counted
    contacts = int(round(float(ncont) / 2))
    if contacts == 0:
        sys.stderr.write("liggghts_impact.py: no particle contact at the end of the run: "
                         "the scene is not what it should be\n")
        return False
    pss = (ngrains + 1) * nsteps / wall_s if wall_s > 0 else float("inf")
    print("peer=liggghts ranks=%d particle_steps_per_s=%.6g wall_s=%.4f grains=%d steps=%d "
          "contacts=%d boulder_contacts=%d atoms_left=%s boulder_z=%.4f boulder_vz=%.4f "
          "pair_s=%.4f neigh_s=%.4f process_s=%.2f rolling=%s"
          % (procs, pss, wall_s, ngrains, nsteps, contacts, int(round(float(bcont))), atoms,
             float(bz), float(bvz), split.get("Pair", float("nan")),
             split.get("Neigh", float("nan")), total, rolling))
    sys.stdout.flush()
    return True


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dir")
    ap.add_argument("--steps", type=int, default=None, help="override scene.json steps")
    ap.add_argument("--ranks", default="1,2", help="comma list of MPI rank counts (default 1,2)")
    ap.add_argument("--work", default=None, help="where to write the input (default DIR/liggghts)")
    ap.add_argument("--liggghts", default=shutil.which("liggghts") or "/usr/bin/liggghts")
    ap.add_argument("--skin", type=float, default=0.05,
                    help="neighbor skin [m] (default 0.05; see the note on neighbour lists)")
    ap.add_argument("--grain-types", type=int, default=16,
                    help="grain radius classes, each its own atom type (default 8; see the "
                         "model mapping)")
    ap.add_argument("--rolling", choices=("epsd3", "epsd2", "off"), default="epsd3",
                    help="rolling model (default epsd3, MODEL.md's rolling stiffness; epsd2 "
                         "is 25x stiffer, a different trajectory, but a whitelisted, "
                         "optimised combination in the packaged build: for its cost only; off: "
                         "no rolling model, the law of bench --no-moments)")
    a = ap.parse_args()

    scene, grains = load(a.dir)
    steps = a.steps if a.steps is not None else int(scene["steps"])
    work = os.path.abspath(a.work or os.path.join(a.dir, "liggghts"))
    if not (a.liggghts and os.access(a.liggghts, os.X_OK)):
        print("peer=liggghts skipped: liggghts executable not found")
        return 0
    script = write_inputs(scene, grains, steps, work, a.skin, a.grain_types, a.rolling)
    mpirun = shutil.which("mpirun")
    ok = True
    for ranks in [int(x) for x in a.ranks.split(",") if x.strip()]:
        if ranks > 1 and not mpirun:
            print("peer=liggghts ranks=%d skipped: mpirun not found" % ranks)
            continue
        ok = run_one(a.liggghts, script, ranks, work, len(grains), mpirun, a.rolling) and ok
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
