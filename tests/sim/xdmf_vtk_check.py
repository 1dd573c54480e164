#!/usr/bin/env python3
"""Opens fragsim's XDMF files with a real XDMF reader and checks them against the run file.

usage: xdmf_vtk_check.py RUN.h5 RUN_snapshots.xdmf FINAL.xdmf

Readers tried, each that is present: VTK's own vtkXdmfReader / vtkXdmf3Reader (VTK builds with
the IOXdmf2/IOXdmf3 modules; Debian's python3-vtk9 has neither) and ParaView's XDMFReader
(Xdmf2), Xdmf3ReaderS and Xdmf3ReaderT (python3-paraview). Ground truth comes from the HDF5
files through h5py. Checks, per reader: the snapshot series has one time step per
/snapshots/time entry with those times; at the first, a middle and the last step the particle
block has N points and N vertex cells, its points are /snapshots/K/position and its point arrays
radius, velocity and fragment equal the run file's; the beam block has M two-point cells with
cell array state = /snapshots/K/beam_state; the final-state file gives /final's particles and
beams. Exit 0 when every reader present agrees, 1 on a mismatch, 77 (ctest SKIP_RETURN_CODE)
when no reader or no h5py is installed, naming what is missing.
"""
import os
import sys

SKIP = 77


def fail(msg):
    print("xdmf check FAILED: " + msg)
    sys.exit(1)


def readers():
    """(name, make(path) -> callable(time) -> vtkMultiBlockDataSet, times(path)) for each reader present."""
    found = []
    try:
        from vtkmodules.vtkIOXdmf2 import vtkXdmfReader  # noqa: F401

        found.append(("vtk vtkXdmfReader", vtk_reader("vtkmodules.vtkIOXdmf2", "vtkXdmfReader")))
    except ImportError:
        pass
    try:
        from vtkmodules.vtkIOXdmf3 import vtkXdmf3Reader  # noqa: F401

        found.append(("vtk vtkXdmf3Reader", vtk_reader("vtkmodules.vtkIOXdmf3", "vtkXdmf3Reader")))
    except ImportError:
        pass
    try:
        from paraview import simple  # noqa: F401

        for proxy, files_key in (("XDMFReader", "FileNames"), ("Xdmf3ReaderS", "FileName"), ("Xdmf3ReaderT", "FileName")):
            found.append(("ParaView " + proxy, paraview_reader(proxy, files_key)))
    except ImportError:
        pass
    return found


def vtk_reader(module, cls):
    def make(path):
        import importlib

        from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as SDDP

        r = getattr(importlib.import_module(module), cls)()
        r.SetFileName(path)
        r.UpdateInformation()
        info = r.GetOutputInformation(0)
        times = list(info.Get(SDDP.TIME_STEPS())) if info.Has(SDDP.TIME_STEPS()) else []

        def at(t):
            if t is None:
                r.Update()
            else:
                r.UpdateTimeStep(t)
            return r.GetOutputDataObject(0)

        return at, times

    return make


def paraview_reader(proxy, files_key):
    def make(path):
        from paraview import servermanager as sm
        from paraview import simple

        r = getattr(simple, proxy)(**{files_key: [path]})
        times = list(r.TimestepValues) if r.TimestepValues else []

        def at(t):
            if t is None:
                r.UpdatePipeline()
            else:
                r.UpdatePipeline(t)
            return sm.Fetch(r)

        return at, times

    return make


def blocks(data):
    """The leaf datasets of a composite data set, in order."""
    out = []
    it = data.NewIterator()
    it.InitTraversal()
    while not it.IsDoneWithTraversal():
        out.append(it.GetCurrentDataObject())
        it.GoToNextItem()
    return out


def as_array(vtk_array):
    import numpy as np

    n, k = vtk_array.GetNumberOfTuples(), vtk_array.GetNumberOfComponents()
    return np.array([vtk_array.GetTuple(i) for i in range(n)]).reshape(n, k).squeeze()


def check_particles(who, block, pos, radius, velocity, fragment):
    import numpy as np

    n = len(radius)
    if block.GetNumberOfPoints() != n:
        fail(f"{who}: {block.GetNumberOfPoints()} points, the run file has {n} particles")
    if block.GetNumberOfCells() != n:
        fail(f"{who}: {block.GetNumberOfCells()} cells for {n} particles (a Polyvertex without connectivity?)")
    pts = as_array(block.GetPoints().GetData())
    if not np.array_equal(pts, pos):
        fail(f"{who}: points differ from the positions (max |diff| {np.abs(pts - pos).max():g} m)")
    pd = block.GetPointData()
    for name, want in (("radius", radius), ("velocity", velocity), ("fragment", fragment)):
        a = pd.GetArray(name)
        if a is None:
            fail(f"{who}: no point array '{name}'")
        if not np.array_equal(as_array(a), want):
            fail(f"{who}: point array '{name}' differs from the run file")


def check_beams(who, block, n, pairs, state):
    import numpy as np

    m = len(state)
    if block.GetNumberOfCells() != m:
        fail(f"{who}: {block.GetNumberOfCells()} beam cells, the run file has {m} beams")
    got = np.array([[block.GetCell(c).GetPointId(0), block.GetCell(c).GetPointId(1)] for c in range(m)])
    if not np.array_equal(got, pairs):
        fail(f"{who}: beam connectivity differs from the run file")
    a = block.GetCellData().GetArray("state")
    if a is None or not np.array_equal(as_array(a), state):
        fail(f"{who}: cell array 'state' missing or different from the run file")
    if block.GetNumberOfPoints() != n:
        fail(f"{who}: beam block has {block.GetNumberOfPoints()} points, expected {n}")


def main():
    if len(sys.argv) != 4:
        print(__doc__)
        return 2
    run, series, final = (os.path.abspath(p) for p in sys.argv[1:])  # Xdmf3 mis-joins a bare file name
    try:
        import h5py
        import numpy as np
    except ImportError:
        print("xdmf check SKIPPED: h5py (python3-h5py) is not installed")
        return SKIP
    found = readers()
    if not found:
        print("xdmf check SKIPPED: no XDMF reader (python3-paraview, or VTK with IOXdmf2/IOXdmf3; "
              "Debian's python3-vtk9 has none)")
        return SKIP

    with h5py.File(run, "r") as f:
        g = f["snapshots"]
        times = np.array(g["time"])
        radius = np.array(g["radius"])
        pairs_index = np.array(g["pairs_index"])
        snaps = {}
        for k in sorted({0, len(times) // 2, len(times) - 1}):
            s = g[f"{k:04d}"]
            snaps[k] = dict(pos=np.array(s["position"]), vel=np.array(s["velocity"]), frag=np.array(s["fragment"]),
                            state=np.array(s["beam_state"]), pairs=np.array(g[f"{pairs_index[k]:04d}"]["beam_pairs"]))
        fin = f["final"]
        final_truth = dict(pos=np.array(fin["particles/position"]), vel=np.array(fin["particles/velocity"]),
                           radius=np.array(fin["particles/radius"]), frag=np.array(fin["particles/fragment"]),
                           pairs=np.array(fin["beams/pairs"]))
        intact = np.array(fin["beams/intact"])
        heal = np.array(fin["beams/heal_count"])
        final_truth["state"] = np.where(intact == 0, 0, np.where(heal > 0, 2, 1))
    n = len(radius)

    for name, make in found:
        at, got_times = make(series)
        if len(got_times) != len(times) or not np.allclose(got_times, times, rtol=1e-15, atol=0):
            fail(f"{name}: time steps {got_times} differ from /snapshots/time {list(times)}")
        for k, s in snaps.items():
            b = blocks(at(float(times[k])))
            if len(b) != 2:
                fail(f"{name}: snapshot {k} has {len(b)} blocks, expected particles and beams")
            check_particles(f"{name}, snapshot {k}", b[0], s["pos"], radius, s["vel"], s["frag"])
            check_beams(f"{name}, snapshot {k}", b[1], n, s["pairs"], s["state"])
        at, _ = make(final)
        b = blocks(at(None))
        if len(b) != 2:
            fail(f"{name}: final state has {len(b)} blocks, expected particles and beams")
        t = final_truth
        check_particles(f"{name}, final state", b[0], t["pos"], t["radius"], t["vel"], t["frag"])
        check_beams(f"{name}, final state", b[1], n, t["pairs"], t["state"])
        print(f"{name}: {len(times)} time steps, {n} particles with radius, velocity, fragment and "
              f"{len(t['state'])} beams with state agree with the run file")
    print(f"xdmf check passed with {len(found)} reader(s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
