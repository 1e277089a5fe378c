# -*- coding: utf-8 -*-
# Peer benchmark: the Talus impact scene run in Yade (Debian package yade 2023.02a).
#
#   yade -n -j T -x deploy/bench/yade_impact.py DIR [STEPS] [--no-twisting | --no-moments]
#
# DIR holds what `talus-engine bench --export DIR` writes: grains.txt (x y z r per line)
# and scene.json. STEPS overrides scene.json's "steps". T is Yade's OpenMP thread count.
# Prints one line:
#   peer=yade threads=T particle_steps_per_s=X wall_s=Y grains=N steps=S contacts=C ...
#       boulder_z=Z boulder_vz=VZ twisting=on|off rolling=on|off
# where particle_steps_per_s = (grains + 1 boulder) * steps / wall_s of the timed loop, and
# the boulder state is after 1 untimed + STEPS timed steps, as `talus-engine bench` runs them.
# --no-twisting sets alphaKtw = 0 (no twisting moment, as LIGGGHTS 3.8 can't have one): a
# reference for LIGGGHTS's trajectory, not MODEL.md (peers.sh --twist-ref).
# --no-moments: no rolling or twisting moment either (the grains' material without the moment
# law, momentRotationLaw=False): the linear spring and Coulomb friction that all three codes
# run alike (deploy/bench/README.md).
#
# Contact law (MODEL.md section 2) mapped onto Yade's CohFrictMat +
# Ip2_CohFrictMat_CohFrictMat_CohFrictPhys + Law2_ScGeom6D_CohFrictPhys_CohesionMoment:
#   kn  = 2 Ea ra Eb rb / (Ea ra + Eb rb)       -> young = normal_modulus
#   ks  = same with E*poisson                   -> poisson = stiffness_ratio (ks = alpha kn)
#   kr  = ktw = alphaKr * ks * ra * rb          -> alphaKr = alphaKtw = rolling_stiffness
#   roll / twist limit = min(eta ra, eta rb) Fn -> etaRoll = etaTwist = rolling_limit
#   mu  = tan(min(phi_a, phi_b))                -> frictionAngle
# Box walls: Ig2_Box_Sphere_ScGeom6D sets radius1 = radius2 = r, so kn = E r, ks = alpha E r.
# The wall material has momentRotationLaw=False, so walls carry no moments (as MODEL.md).
# No cohesion: isCohesive=False and zero cohesions; then every contact is "cohesionBroken"
# and the moment law only runs with always_use_moment_law=True. useIncrementalForm=True
# gives the incremental elastic-plastic moments of MODEL.md (the total form is not plastic).
# NewtonIntegrator(damping=0): no numerical damping; no viscous damping in the law.
import sys, os, json, math, time

from yade import O, utils
from yade.wrapper import (CohFrictMat, ForceResetter, InsertionSortCollider, Bo1_Sphere_Aabb,
                          Bo1_Box_Aabb, InteractionLoop, Ig2_Sphere_Sphere_ScGeom6D,
                          Ig2_Box_Sphere_ScGeom6D, Ip2_CohFrictMat_CohFrictMat_CohFrictPhys,
                          Law2_ScGeom6D_CohFrictPhys_CohesionMoment, NewtonIntegrator)

WARMUP_STEPS = 1  # builds the collider's lists and the contacts, untimed; as talus-engine bench (one untimed step)


def fail(msg):
    sys.stderr.write("yade_impact.py: error: " + msg + "\n")
    sys.stderr.flush()
    os._exit(2)  # sys.exit inside yade -x can drop into the interpreter; leave for sure


def load(directory):
    scene_path = os.path.join(directory, "scene.json")
    grains_path = os.path.join(directory, "grains.txt")
    for p in (scene_path, grains_path):
        if not os.path.isfile(p):
            fail("missing " + p + " (write it with: talus-engine bench --export DIR)")
    with open(scene_path) as f:
        scene = json.load(f)
    grains = []
    with open(grains_path) as f:
        for n, line in enumerate(f, 1):
            parts = line.split()
            if not parts or parts[0].startswith("#"):
                continue
            if len(parts) != 4:
                fail("%s:%d: expected 'x y z r', got %r" % (grains_path, n, line.strip()))
            grains.append(tuple(float(v) for v in parts))
    if not grains:
        fail(grains_path + " holds no grain")
    return scene, grains


def main():
    args = [a for a in sys.argv[1:] if a]
    moments = "--no-moments" not in args
    twisting = "--no-twisting" not in args and moments
    args = [a for a in args if a not in ("--no-twisting", "--no-moments")]
    if not args:
        fail("usage: yade -n [-j T] -x yade_impact.py DIR [STEPS] [--no-twisting | --no-moments]")
    directory = args[0]
    scene, grains = load(directory)
    steps = int(args[1]) if len(args) > 1 else int(scene["steps"])
    b = scene["boulder"]
    E = float(scene["normal_modulus"])
    alpha = float(scene["stiffness_ratio"])
    phi = math.radians(float(scene["friction_deg"]))
    beta = float(scene["rolling_stiffness"])
    eta = float(scene["rolling_limit"])
    rho = float(scene["density"])
    g = float(scene["gravity"])
    L, W, H = float(scene["length"]), float(scene["width"]), float(scene["height"])

    common = dict(young=E, poisson=alpha, frictionAngle=phi, density=rho,
                  isCohesive=False, normalCohesion=0.0, shearCohesion=0.0, fragile=True,
                  alphaKr=beta, alphaKtw=beta if twisting else 0.0, etaRoll=eta, etaTwist=eta)
    grain_mat = O.materials.append(CohFrictMat(momentRotationLaw=moments, label="grain", **common))
    wall_mat = O.materials.append(CohFrictMat(momentRotationLaw=False, label="wall", **common))

    # Box walls: thick slabs whose inner faces are z=0, x=0, x=L, y=0, y=W. The side walls
    # reach well above the boulder so nothing escapes sideways over them.
    t = 1.0
    top = max(H, float(b["z"]) + float(b["radius"])) * 2.0 + 2.0
    zc = top / 2.0
    walls = [
        utils.box(center=(L / 2, W / 2, -t), extents=(L / 2 + 2 * t, W / 2 + 2 * t, t)),
        utils.box(center=(-t, W / 2, zc), extents=(t, W / 2 + 2 * t, zc)),
        utils.box(center=(L + t, W / 2, zc), extents=(t, W / 2 + 2 * t, zc)),
        utils.box(center=(L / 2, -t, zc), extents=(L / 2, t, zc)),
        utils.box(center=(L / 2, W + t, zc), extents=(L / 2, t, zc)),
    ]
    for w in walls:
        w.material = O.materials[wall_mat]
        w.state.blockedDOFs = "xyzXYZ"
        w.dynamic = False
    O.bodies.append(walls)

    spheres = [utils.sphere((x, y, z), r, material=grain_mat) for (x, y, z, r) in grains]
    O.bodies.append(spheres)
    boulder = utils.sphere((float(b["x"]), float(b["y"]), float(b["z"])), float(b["radius"]),
                           material=grain_mat)
    boulder_id = O.bodies.append(boulder)
    O.bodies[boulder_id].state.vel = (float(b.get("vx", 0.0)), float(b.get("vy", 0.0)),
                                      float(b["vz"]))

    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()]),
        InteractionLoop(
            [Ig2_Sphere_Sphere_ScGeom6D(), Ig2_Box_Sphere_ScGeom6D()],
            [Ip2_CohFrictMat_CohFrictMat_CohFrictPhys()],
            [Law2_ScGeom6D_CohFrictPhys_CohesionMoment(useIncrementalForm=True,
                                                        always_use_moment_law=True)],
        ),
        NewtonIntegrator(damping=0.0, gravity=(0, 0, -g)),
    ]
    O.dt = float(scene["dt"])

    O.run(WARMUP_STEPS, True)
    t0 = time.perf_counter()
    O.run(steps, True)
    wall_s = time.perf_counter() - t0

    real = [i for i in O.interactions if i.isReal]
    nwall = sum(1 for i in real if i.id1 < len(walls) or i.id2 < len(walls))
    nboul = sum(1 for i in real if boulder_id in (i.id1, i.id2))
    bz = O.bodies[boulder_id].state.pos[2]
    bvz = O.bodies[boulder_id].state.vel[2]
    for v in (bz, bvz):
        if not math.isfinite(v):
            fail("non-finite boulder state after the run (unstable)")
    if len(real) - nwall == 0:
        fail("no particle contact at the end of the run: the scene is not what it should be")
    n = len(grains)
    pss = (n + 1) * steps / wall_s
    print("peer=yade threads=%d particle_steps_per_s=%.6g wall_s=%.4f grains=%d steps=%d "
          "contacts=%d wall_contacts=%d boulder_contacts=%d boulder_z=%.4f boulder_vz=%.4f "
          "twisting=%s rolling=%s"
          % (O.numThreads, pss, wall_s, n, steps, len(real), nwall, nboul, bz, bvz,
             "on" if twisting else "off", "on" if moments else "off"))
    sys.stdout.flush()


try:
    main()
except SystemExit:
    raise
except Exception as e:  # make failures visible and non-zero even under yade -x
    import traceback
    traceback.print_exc()
    fail(repr(e))
sys.stdout.flush()
os._exit(0)
