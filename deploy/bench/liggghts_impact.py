#!/usr/bin/env python3
"""Peer benchmark: the Talus impact scene run in LIGGGHTS (Debian package liggghts 3.8).

    python3 deploy/bench/liggghts_impact.py DIR [--steps N] [--ranks 1,2] [--work WDIR]
                                                [--liggghts PATH] [--skin S]

DIR holds what `talus-engine bench --export DIR` writes (grains.txt: `x y z r` per line;
scene.json). The script writes a LIGGGHTS input script and data file into WDIR (default
DIR/liggghts), runs `liggghts -in` serially and, for ranks > 1 when `mpirun` exists,
`mpirun --allow-run-as-root -np R liggghts -in`, and prints per run:

    peer=liggghts ranks=R particle_steps_per_s=X wall_s=Y grains=N steps=S contacts=C ...

wall_s is LIGGGHTS's own "Loop time" of the timed run (setup, data reading and the first
few warm-up steps that build the neighbour lists are excluded);
particle_steps_per_s = (grains + 1 boulder) * steps / wall_s. pair_s / neigh_s are LIGGGHTS's
own split of that loop time (force computation vs neighbour-list builds).

Neighbour lists: `neighbor SKIN bin`. LIGGGHTS (like LAMMPS) sizes its bins and its stencil by
the LARGEST pair cut-off, here boulder-grain (R + r_max + skin), so every grain scans a
stencil of ~2R radius at each rebuild: with a big boulder the rebuilds are much dearer than
in a monodisperse bed. `neighbor ... multi`, which would size stencils per type pair, finds
no granular contact at all in the packaged 3.8 (checked), so it is not offered. The skin
(default 0.05 m, the top of the 0.01-0.05 m range) trades rebuild frequency against list
length; pass --skin to study it.

Model mapping (MODEL.md section 2 vs LIGGGHTS), chosen so that the *work per contact* is the
same kind as ours; the numbers are not bit-comparable:
  * pair_style gran model hooke/stiffness tangential history rolling_friction epsd2
    - linear normal spring, incremental tangential spring with a Coulomb cap mu F_n,
      elastic-plastic rolling torque capped at rmu * reff * F_n: the same cost structure as
      a linear Cundall-Strack contact with rolling resistance.
  * hooke/stiffness takes CONSTANT k_n, k_t per atom-type pair, not radius dependent. We take
    them from the MEAN grain radius r_m (types: 1 grain, 2 boulder, 3 walls):
        grain-grain   k_n = 2 E r_m r_m/(r_m + r_m) = E r_m
        grain-boulder k_n = 2 E r_m R/(r_m + R)
        boulder-boulder k_n = E R
        X-wall        k_n = E r_X (r_X = r_m or R), as MODEL.md's wall rule E r
    and k_t = alpha k_n everywhere.
  * no damping at all: gamman = gammat = 0 and tangential_damping off; fix nve/sphere only
    (no viscous or numerical damping, like MODEL.md's impact runs).
  * mu = tan(phi) for every pair.
  * epsd2 rolling: k_r = k_t reff^2 with reff = r_i r_j/(r_i + r_j) (fixed by LIGGGHTS; ours
    is beta k_s r_A r_B, i.e. ~ 4 beta = 0.04 of LIGGGHTS's for equal spheres) and the cap
    rmu reff F_n; rmu per type pair is set to eta min(r_i, r_j)/reff so the cap equals
    MODEL.md's eta min(r_A, r_B) F_n at the mean radii. epsd2 has no twisting moment.
  * walls: fix wall/gran primitive planes z=0, x=0, x=L, y=0, y=W with the same normal and
    tangential model and no rolling model (MODEL.md: walls carry no moments).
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

WARMUP_STEPS = 5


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
    """fix property/global line for a symmetric 3x3 per-type-pair table (row-major)."""
    flat = " ".join("%.10g" % values[i][j] for i in range(3) for j in range(3))
    return "fix %s all property/global %s peratomtypepair 3 %s" % (name, name, flat)


def write_inputs(scene, grains, steps, work, skin):
    os.makedirs(work, exist_ok=True)
    b = scene["boulder"]
    E = float(scene["normal_modulus"])
    alpha = float(scene["stiffness_ratio"])
    mu = math.tan(math.radians(float(scene["friction_deg"])))
    eta = float(scene["rolling_limit"])
    rho = float(scene["density"])
    g = float(scene["gravity"])
    dt = float(scene["dt"])
    L, W, H = float(scene["length"]), float(scene["width"]), float(scene["height"])
    R = float(b["radius"])
    radii = [r for (_, _, _, r) in grains]
    rm = sum(radii) / len(radii)
    rmax = max(radii)

    rad = {0: rm, 1: R, 2: None}  # type index 0 grain, 1 boulder, 2 wall (infinite radius)

    def kn(i, j):
        ri, rj = rad[i], rad[j]
        if ri is None and rj is None:
            return E * rm  # wall-wall: never used
        if ri is None or rj is None:
            return E * (rj if ri is None else ri)
        return 2.0 * E * ri * rj / (ri + rj)

    def rmu(i, j):
        ri, rj = rad[i], rad[j]
        if ri is None or rj is None:
            return 0.0  # wall contacts have no rolling model anyway
        reff = ri * rj / (ri + rj)
        return eta * min(ri, rj) / reff

    KN = [[kn(i, j) for j in range(3)] for i in range(3)]
    KT = [[alpha * KN[i][j] for j in range(3)] for i in range(3)]
    ZERO = [[0.0] * 3 for _ in range(3)]
    MU = [[mu] * 3 for _ in range(3)]
    RMU = [[rmu(i, j) for j in range(3)] for i in range(3)]

    margin = 2.0 * rmax
    zhi = 3.0 * max(H, float(b["z"]) + R) + 2.0
    data = os.path.join(work, "impact.data")
    with open(data, "w") as f:
        f.write("Talus impact scene for LIGGGHTS (generated by liggghts_impact.py)\n\n")
        f.write("%d atoms\n3 atom types\n\n" % (len(grains) + 1))
        f.write("%.10g %.10g xlo xhi\n" % (-margin, L + margin))
        f.write("%.10g %.10g ylo yhi\n" % (-margin, W + margin))
        f.write("%.10g %.10g zlo zhi\n\n" % (-margin, zhi))
        f.write("Atoms\n\n")  # atom_style sphere: id type diameter density x y z
        for n, (x, y, z, r) in enumerate(grains, 1):
            f.write("%d 1 %.10g %.10g %.10g %.10g %.10g\n" % (n, 2 * r, rho, x, y, z))
        f.write("%d 2 %.10g %.10g %.10g %.10g %.10g\n"
                % (len(grains) + 1, 2 * R, rho, float(b["x"]), float(b["y"]), float(b["z"])))

    # fix wall/gran: models first, then the wall primitive, then the model keywords
    wall_model = "model hooke/stiffness tangential history"
    wall_opts = "tangential_damping off"
    lines = [
        "# generated by deploy/bench/liggghts_impact.py -- see its docstring for the model map",
        "units si",
        "atom_style sphere",
        "atom_modify map array",
        "boundary f f f",
        "newton off",
        "communicate single vel yes",
        "processors * * 1",
        "read_data %s" % data,
        "neighbor %.6g bin" % skin,
        "neigh_modify delay 0",
        matrix("kn", KN),
        matrix("kt", KT),
        matrix("gamman", ZERO),
        matrix("gammat", ZERO),
        matrix("coefficientFriction", MU),
        matrix("coefficientRollingFriction", RMU),
        "pair_style gran model hooke/stiffness tangential history rolling_friction epsd2 "
        "tangential_damping off",
        "pair_coeff * *",
        "timestep %.10g" % dt,
        "fix gravi all gravity %.10g vector 0.0 0.0 -1.0" % g,
        "fix wz0 all wall/gran %s primitive type 3 zplane 0.0 %s" % (wall_model, wall_opts),
        "fix wx0 all wall/gran %s primitive type 3 xplane 0.0 %s" % (wall_model, wall_opts),
        "fix wx1 all wall/gran %s primitive type 3 xplane %.10g %s" % (wall_model, L, wall_opts),
        "fix wy0 all wall/gran %s primitive type 3 yplane 0.0 %s" % (wall_model, wall_opts),
        "fix wy1 all wall/gran %s primitive type 3 yplane %.10g %s" % (wall_model, W, wall_opts),
        "group boulder type 2",
        "velocity boulder set %.10g %.10g %.10g units box"
        % (float(b.get("vx", 0.0)), float(b.get("vy", 0.0)), float(b["vz"])),
        "fix integr all nve/sphere",
        "compute cont all contact/atom",
        "compute ncont all reduce sum c_cont",
        "compute bcont boulder reduce sum c_cont",
        "variable bz equal xcm(boulder,z)",
        "variable bvz equal vcm(boulder,z)",
        "thermo_style custom step atoms ke c_ncont c_bcont v_bz v_bvz",
        "thermo_modify lost ignore norm no",
        "thermo %d" % max(1, steps),
        "run %d" % WARMUP_STEPS,
        "run %d" % steps,
    ]
    script = os.path.join(work, "impact.in")
    with open(script, "w") as f:
        f.write("\n".join(lines) + "\n")
    return script, rm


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


def run_one(exe, script, ranks, work, ngrains, mpirun):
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
          "pair_s=%.4f neigh_s=%.4f process_s=%.2f"
          % (procs, pss, wall_s, ngrains, nsteps, contacts, int(round(float(bcont))), atoms,
             float(bz), float(bvz), split.get("Pair", float("nan")),
             split.get("Neigh", float("nan")), total))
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
    a = ap.parse_args()

    scene, grains = load(a.dir)
    steps = a.steps if a.steps is not None else int(scene["steps"])
    work = os.path.abspath(a.work or os.path.join(a.dir, "liggghts"))
    if not (a.liggghts and os.access(a.liggghts, os.X_OK)):
        print("peer=liggghts skipped: liggghts executable not found")
        return 0
    script, rm = write_inputs(scene, grains, steps, work, a.skin)
    mpirun = shutil.which("mpirun")
    ok = True
    for ranks in [int(x) for x in a.ranks.split(",") if x.strip()]:
        if ranks > 1 and not mpirun:
            print("peer=liggghts ranks=%d skipped: mpirun not found" % ranks)
            continue
        ok = run_one(a.liggghts, script, ranks, work, len(grains), mpirun) and ok
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
