#!/usr/bin/env python3
"""VTK's unstructured-grid volume mappers for `curvipeel error-vs-time --vtk-python PY`.

usage: vtk_error_vs_time.py JOB.json

curvipeel writes JOB.json and the grid it renders (the same nodes, the same scalar);
this script renders that grid with VTK 9 and prints one JSON object on stdout.
It needs only `vtk` and `numpy` (`python3 -m venv ENV && ENV/bin/pip install vtk numpy`).

JOB.json:
  grid          file: dims as 3 little-endian u32, then the node positions (f64 x, y, z,
                i fastest), then the node scalars (f32)
  camera        curvipeel's camera, in vtkCamera's terms (position, focal_point, view_up,
                view_angle, parallel_projection, parallel_scale)
  tf            VTK's transfer function: opacity_points [[s, tau]] (tau per world unit,
                linear in s) and color_points [[s, r, g, b]]
  size          image width = height in pixels
  frames        frames per run: frame 0, then frames 1.. timed each after Azimuth(+2 deg),
                as the benchmark kit times them; then the camera is reset and one more
                frame is rendered and read back for the error
  runs          [{"name", "mapper": "bunyk"|"pt", "image_sample_distance"}]
  out_dir       where the images go (raw RGB8, row 0 at the bottom, as glReadPixels)
  probe_points  optional file of f64 x, y, z: the tetrahedral interpolant there
                (vtkProbeFilter) goes to out_dir/probe.bin (f64 value, f64 valid 0/1)

The grid becomes tetrahedra with vtkDataSetTriangleFilter (5 per hexahedron, the split
alternating with the parity of i + j + k), as VTK's mappers need.

Bunyk casts its rays through pixel corners, curvipeel through pixel centres: the Bunyk
camera's window centre is moved by half a (sampled) pixel, so that its rays meet the
centres of the image's pixels, where the reference is taken (vtkCamera::SetWindowCenter,
a shift of the projection, not a turn of the camera).
"""
import json
import os
import statistics
import sys
import time

os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")

import numpy as np  # noqa: E402
import vtk  # noqa: E402
from vtk.util.numpy_support import numpy_to_vtk, vtk_to_numpy  # noqa: E402


def read_grid(path):
    with open(path, "rb") as fh:
        dims = np.frombuffer(fh.read(12), dtype="<u4").astype(int)
        n = int(dims.prod())
        xyz = np.frombuffer(fh.read(24 * n), dtype="<f8").reshape(n, 3)
        scalars = np.frombuffer(fh.read(4 * n), dtype="<f4")
    if scalars.size != n:
        raise SystemExit("%s: expected %d nodes, found a shorter file" % (path, n))
    sg = vtk.vtkStructuredGrid()
    sg.SetDimensions(*dims)
    pts = vtk.vtkPoints()
    pts.SetDataTypeToDouble()
    pts.SetData(numpy_to_vtk(np.ascontiguousarray(xyz), deep=1))
    sg.SetPoints(pts)
    a = numpy_to_vtk(np.ascontiguousarray(scalars), deep=1)
    a.SetName("scalar")
    sg.GetPointData().SetScalars(a)
    f = vtk.vtkDataSetTriangleFilter()
    f.SetInputData(sg)
    f.TetrahedraOnlyOn()
    f.Update()
    ug = vtk.vtkUnstructuredGrid()
    ug.ShallowCopy(f.GetOutput())
    ug.GetPointData().SetActiveScalars("scalar")
    return ug


def probe(ug, points_path, out_path):
    xyz = np.fromfile(points_path, dtype="<f8").reshape(-1, 3)
    poly = vtk.vtkPolyData()
    pts = vtk.vtkPoints()
    pts.SetDataTypeToDouble()
    pts.SetData(numpy_to_vtk(np.ascontiguousarray(xyz), deep=1))
    poly.SetPoints(pts)
    p = vtk.vtkProbeFilter()
    p.SetInputData(poly)
    p.SetSourceData(ug)
    p.Update()
    out = p.GetOutput()
    values = vtk_to_numpy(out.GetPointData().GetArray("scalar")).astype("<f8")
    valid = vtk_to_numpy(out.GetPointData().GetArray(p.GetValidPointMaskArrayName())).astype("<f8")
    np.stack([values, valid], axis=1).astype("<f8").tofile(out_path)
    return int(valid.sum())


def volume_property(tf, mapper):
    # Projected tetrahedra take the extinction as opacity / ScalarOpacityUnitDistance from a
    # [0, 1] table: the unit distance brings the largest tau to 1 (with unit 1 a larger tau is
    # clipped to 1). Bunyk's linear integrator gives the same image either way (checked on
    # Blunt Fin at 64x64): it keeps unit 1, as the benchmark kit.
    tau_max = max(o for _, o in tf["opacity_points"])
    unit = 1.0 / tau_max if mapper == "pt" and tau_max > 1.0 else 1.0
    op = vtk.vtkPiecewiseFunction()
    for s, o in tf["opacity_points"]:
        op.AddPoint(s, o * unit)
    col = vtk.vtkColorTransferFunction()
    col.SetColorSpaceToRGB()
    for s, r, g, b in tf["color_points"]:
        col.AddRGBPoint(s, r, g, b)
    prop = vtk.vtkVolumeProperty()
    prop.SetScalarOpacity(op)
    prop.SetColor(col)
    prop.SetScalarOpacityUnitDistance(unit)
    prop.SetInterpolationTypeToLinear()
    prop.ShadeOff()
    prop.IndependentComponentsOn()
    return prop


def make_mapper(run):
    if run["mapper"] == "pt":
        return vtk.vtkProjectedTetrahedraMapper()
    if run["mapper"] != "bunyk":
        raise SystemExit("unknown mapper %r (bunyk or pt)" % run["mapper"])
    m = vtk.vtkUnstructuredGridVolumeRayCastMapper()
    m.SetRayCastFunction(vtk.vtkUnstructuredGridBunykRayCastFunction())
    m.AutoAdjustSampleDistancesOff()
    m.SetImageSampleDistance(run["image_sample_distance"])
    # Exact for a transfer function linear in s and the linear interpolant.
    m.SetRayIntegrator(vtk.vtkUnstructuredGridLinearRayIntegrator())
    return m


def set_camera(cam, c, run, size):
    cam.SetFocalPoint(*c["focal_point"])
    cam.SetPosition(*c["position"])
    cam.SetViewUp(*c["view_up"])
    cam.SetViewAngle(c["view_angle"])
    cam.SetParallelProjection(1 if c["parallel_projection"] else 0)
    cam.SetParallelScale(c["parallel_scale"])
    if run["mapper"] == "bunyk":
        # Half a sampled pixel, in [-1, 1] viewport units (see the module docs).
        shift = run["image_sample_distance"] / size
        cam.SetWindowCenter(shift, shift)


def render_run(ug, job, run):
    size = job["size"]
    renwin = vtk.vtkRenderWindow()
    renwin.SetOffScreenRendering(1)
    renwin.SetSize(size, size)
    renwin.SetMultiSamples(0)
    ren = vtk.vtkRenderer()
    ren.SetBackground(0.0, 0.0, 0.0)
    renwin.AddRenderer(ren)
    cam = vtk.vtkCamera()
    set_camera(cam, job["camera"], run, size)
    ren.SetActiveCamera(cam)
    ren.ResetCameraClippingRange(ug.GetBounds())
    mapper = make_mapper(run)
    mapper.SetInputData(ug)
    mapper.SetScalarModeToUsePointFieldData()
    mapper.SelectScalarArray("scalar")
    vol = vtk.vtkVolume()
    vol.SetMapper(mapper)
    vol.SetProperty(volume_property(job["tf"], run["mapper"]))
    vol.VisibilityOff()
    ren.AddVolume(vol)
    renwin.Render()  # GL context and background, without the volume (not timed)
    renwin.WaitForCompletion()
    vol.VisibilityOn()
    frames = []
    for i in range(job["frames"]):
        if i > 0:
            cam.Azimuth(2.0)
            ren.ResetCameraClippingRange(ug.GetBounds())
        t = time.perf_counter()
        renwin.Render()
        renwin.WaitForCompletion()
        frames.append(time.perf_counter() - t)
        print("%s frame %d: %.4f s" % (run["name"], i, frames[-1]), file=sys.stderr, flush=True)
    set_camera(cam, job["camera"], run, size)
    ren.ResetCameraClippingRange(ug.GetBounds())
    renwin.Render()
    renwin.WaitForCompletion()
    w2i = vtk.vtkWindowToImageFilter()
    w2i.SetInput(renwin)
    w2i.ShouldRerenderOff()
    w2i.ReadFrontBufferOff()
    w2i.SetInputBufferTypeToRGB()
    w2i.Update()
    rgb = vtk_to_numpy(w2i.GetOutput().GetPointData().GetScalars()).astype(np.uint8)
    if rgb.size != 3 * size * size:
        raise SystemExit("%s: read back %d bytes, expected %d" % (run["name"], rgb.size, 3 * size * size))
    path = os.path.join(job["out_dir"], "%s.rgb" % run["name"])
    rgb.tofile(path)
    later = frames[1:]
    return {"name": run["name"], "first_frame_s": frames[0], "frames_s": frames,
            "median_frame_s": statistics.median(later), "min_frame_s": min(later),
            "max_frame_s": max(later), "image": path}


def main():
    if len(sys.argv) != 2:
        raise SystemExit(__doc__.split("\n\n")[1])
    with open(sys.argv[1]) as fh:
        job = json.load(fh)
    if job["frames"] < 2:
        raise SystemExit("frames must be >= 2 (frame 0, then the timed ones)")
    t = time.perf_counter()
    ug = read_grid(job["grid"])
    out = {"vtk": vtk.vtkVersion.GetVTKVersion(), "tets": ug.GetNumberOfCells(),
           "load_and_tetrahedralize_s": time.perf_counter() - t, "runs": []}
    if job.get("probe_points"):
        path = os.path.join(job["out_dir"], "probe.bin")
        out["probe_valid"] = probe(ug, job["probe_points"], path)
        out["probe"] = path
    for run in job["runs"]:
        out["runs"].append(render_run(ug, job, run))
    print(json.dumps(out), flush=True)


if __name__ == "__main__":
    main()
