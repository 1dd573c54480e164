# The YADE side of the peer case (tests/bench/peers/README.md), with COH (bond cohesion [Pa]) and GEOBASE
# from the environment: COH=1e30 turns breaking off for the like-for-like run beside
# bench_sim_peer (bench_sim_peer.sh runs both).
# YADE 2023.02a (Debian) benchmark: bonded sphere (CohFrictMat / CohFrictPhys, normal+shear cohesion,
# bending+twisting moments) hitting a fixed wall.
# Run:  GEOM=file NSTEPS=2000 yade -n -x -j1 impact_yade.py      (or -j2 for 2 OpenMP threads)
# GEOM=file   : identical particles + bond list as the ESyS run (GEOBASE.xyzr/.bonds, mm -> m)
# GEOM=native : YADE's own generator pack.randomDensePack(pack.inSphere) and YADE's own bonding
#               (all pairs within interactionDetectionFactor*(r1+r2) bonded on the first step)
import os, time, math
from yade import pack, utils
GEOM = os.environ.get("GEOM", "file")
NSTEPS = int(os.environ.get("NSTEPS", "2000"))
V = float(os.environ.get("V", "100.0"))
DT = float(os.environ.get("DT", "5e-8"))
VTK = int(os.environ.get("VTK", "0"))            # VTK output every VTK steps (0 = none)
E, NU, RHO = 3.0e10, 0.25, 2500.0
COH = float(os.environ.get("COH", "3.0e7"))       # ESyS BrittleBeam cohesion (Pa); 1e30: no breaking
# YADE: adhesion force = cohesion * min(r1,r2)^2, ESyS: strength * pi * rmean^2 -> scale by pi to match
L = 1e-3
t_setup = time.time()
O.materials.append(CohFrictMat(young=E, poisson=NU, density=RHO, frictionAngle=math.atan(0.6),
                               normalCohesion=math.pi * COH, shearCohesion=math.pi * COH, momentRotationLaw=True,
                               isCohesive=True, fragile=True, label='rock'))
O.materials.append(FrictMat(young=E, poisson=NU, density=RHO, frictionAngle=math.atan(0.6), label='wallmat'))

bond_pairs = None
if GEOM == "file":
    base = os.environ.get("GEOBASE", "tests/bench/peers/sphere24k")  # default: run from the repository root
    idmap = {}
    sph = []
    for l in open(base + ".xyzr"):
        pid, x, y, z, r = l.split()
        idmap[pid] = len(sph)
        sph.append(((float(x) * L, float(y) * L, float(z) * L), float(r) * L))
    bond_pairs = []
    for l in open(base + ".bonds"):
        a, b, tag = l.split()
        bond_pairs.append((idmap[a], idmap[b]))
    IDF = 1.0
else:
    Rs = float(os.environ.get("RS", "23.1")) * L
    sp = pack.randomDensePack(pack.inSphere((0, 0, 0), Rs), radius=0.75 * L, rRelFuzz=1.0 / 3.0,
                              spheresInCell=int(os.environ.get("CELL", "2000")), returnSpherePack=True,
                              memoizeDb='/tmp/yade_rdp_memo.sqlite')
    sph = [(tuple(c), r) for c, r in sp]
    IDF = float(os.environ.get("IDF", "1.05"))   # bond pairs with gap < (IDF-1)*(r1+r2)
t_pack = time.time() - t_setup

ids = O.bodies.append([sphere(c, r, material='rock') for c, r in sph])
ymin = min(c[1] - r for c, r in sph)
wid = O.bodies.append(utils.wall(ymin, axis=1, sense=1, material='wallmat'))
N = len(ids)
for i in ids:
    O.bodies[i].state.vel = Vector3(0, -V, 0)

O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(aabbEnlargeFactor=IDF, label='bo1s'), Bo1_Wall_Aabb()],
                          verletDist=0.2 * L, label='collider'),
    InteractionLoop(
        [Ig2_Sphere_Sphere_ScGeom6D(interactionDetectionFactor=IDF, label='ig2ss'), Ig2_Wall_Sphere_ScGeom()],
        [Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(setCohesionNow=(GEOM != "file"), setCohesionOnNewContacts=False, label='ip2'),
         Ip2_FrictMat_FrictMat_FrictPhys()],
        [Law2_ScGeom6D_CohFrictPhys_CohesionMoment(useIncrementalForm=True, always_use_moment_law=False, label='law'),
         Law2_ScGeom_FrictPhys_CundallStrack()]),
    NewtonIntegrator(damping=0.0, label='newton'),
]
if VTK > 0:
    from yade import export
    O.engines += [VTKRecorder(fileName='vtk/impact-', recorders=['spheres', 'velocity', 'intr'], iterPeriod=VTK)]
O.dt = DT

if GEOM == "file":
    # create exactly the ESyS bond list as cohesive interactions
    ip2.setCohesionNow = True
    for a, b in bond_pairs:
        createInteraction(a, b)
    ip2.setCohesionNow = False
    O.step()
else:
    O.step()                                     # bonds all near neighbours on the first step
    bo1s.aabbEnlargeFactor = -1; ig2ss.interactionDetectionFactor = -1; ip2.setCohesionNow = False
def intact():
    return sum(1 for i in O.interactions if isinstance(i.phys, CohFrictPhys) and not i.phys.cohesionBroken
               and i.id1 != wid and i.id2 != wid)
nb0 = intact()
print("SETUP N=%d bonds=%d bonds_per_particle=%.2f pack_s=%.1f setup_s=%.1f PWaveTimeStep=%.3g dt=%.3g"
      % (N, nb0, nb0 / N, t_pack, time.time() - t_setup, PWaveTimeStep(), O.dt))
ek0 = utils.kineticEnergy()
import resource
def cpu():
    r = resource.getrusage(resource.RUSAGE_SELF); return r.ru_utime + r.ru_stime
c0 = cpu(); t0 = time.time()
O.run(NSTEPS - 1, True)                          # first step already done above
t = time.time() - t0; c = cpu() - c0
nb1 = intact()
# fragment (cluster) count by connected components of intact bonds, done by hand (not built in)
import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
pairs = np.array([(i.id1, i.id2) for i in O.interactions if isinstance(i.phys, CohFrictPhys)
                  and not i.phys.cohesionBroken and i.id1 != wid and i.id2 != wid]).reshape(-1, 2)
g = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(N + 1, N + 1))
ncomp, lab = connected_components(g, directed=False)
sizes = np.bincount(lab[:N])
print("RESULT code=yade GEOM=%s threads=%s N=%d bonds0=%d bonds_end=%d steps=%d run_s=%.3f s_per_step=%.5f "
      "particle_steps_per_s=%.3e cpu_s=%.2f cpu_s_per_step=%.5f loadavg_end=%s ekin0=%.2f ekin_end=%.2f "
      "n_fragments=%d largest=%d singles=%d collider_runs=%d"
      % (GEOM, os.environ.get("OMP_NUM_THREADS", "?"), N, nb0, nb1, NSTEPS, t, t / (NSTEPS - 1),
         N * (NSTEPS - 1) / t, c, c / (NSTEPS - 1), open("/proc/loadavg").read().split()[0], ek0, utils.kineticEnergy(), len(sizes[sizes > 0]), sizes.max(), (sizes == 1).sum(), collider.numAction))
