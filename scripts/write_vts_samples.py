#!/usr/bin/env python3
"""Writes one small warped structured grid in the encodings VTK's
vtkXMLStructuredGridWriter has, into tests/data/vts/ (or the folder given).

    python3 -m venv /tmp/vtkenv && /tmp/vtkenv/bin/pip install vtk numpy
    /tmp/vtkenv/bin/python scripts/write_vts_samples.py [OUTDIR]

The grid: 8x7x5 nodes (168 cells), node (i, j, k) at a warped position,
point scalar "T"; every value is a float32 value, stored as Float64 (or,
in the *_f32 files, as Float32), so that every file holds the same grid
exactly. tests/readers_vtk_written.rs reads them all and renders each
bit for bit the same. Names: MODE_CODEC_HEADER_ORDER[_f32].vts with MODE
ascii | binary (inline base64) | raw (appended raw) | b64 (appended
base64), CODEC none | zlib | lz4 | lzma, HEADER u32 | u64, ORDER le | be.
A manifest (manifest.txt) lists the files with the VTK version.
"""
import math
import os
import sys

import numpy as np
import vtk
from vtk.util.numpy_support import numpy_to_vtk

DIMS = (8, 7, 5)


def grid(float32_arrays):
    nx, ny, nz = DIMS
    pts, vals = [], []
    for k in range(nz):
        for j in range(ny):
            for i in range(nx):
                x = i + 0.2 * math.sin(0.7 * j + 0.3 * k)
                y = 0.8 * j + 0.15 * math.cos(0.9 * i)
                z = 0.6 * k + 0.1 * math.sin(0.5 * i + 0.4 * j)
                pts.append((x, y, z))
                vals.append(math.exp(-((i - 4) ** 2 + (j - 3) ** 2) / 8.0) + 0.1 * k)
    # float32 values, whatever the stored type
    pts = np.array(pts, dtype=np.float32)
    vals = np.array(vals, dtype=np.float32)
    dtype = np.float32 if float32_arrays else np.float64
    pts = pts.astype(dtype)
    vals = vals.astype(dtype)
    points = vtk.vtkPoints()
    points.SetData(numpy_to_vtk(pts, deep=True))
    sg = vtk.vtkStructuredGrid()
    sg.SetDimensions(*DIMS)
    sg.SetPoints(points)
    t = numpy_to_vtk(vals, deep=True)
    t.SetName("T")
    sg.GetPointData().AddArray(t)
    return sg


def write(out, name, sg, mode, codec, header, order):
    w = vtk.vtkXMLStructuredGridWriter()
    w.SetFileName(os.path.join(out, name))
    w.SetInputData(sg)
    {"ascii": w.SetDataModeToAscii, "binary": w.SetDataModeToBinary,
     "raw": w.SetDataModeToAppended, "b64": w.SetDataModeToAppended}[mode]()
    w.SetEncodeAppendedData(mode == "b64")
    {"none": w.SetCompressorTypeToNone, "zlib": w.SetCompressorTypeToZLib,
     "lz4": w.SetCompressorTypeToLZ4, "lzma": w.SetCompressorTypeToLZMA}[codec]()
    {"u32": w.SetHeaderTypeToUInt32, "u64": w.SetHeaderTypeToUInt64}[header]()
    {"le": w.SetByteOrderToLittleEndian, "be": w.SetByteOrderToBigEndian}[order]()
    assert w.Write() == 1, name


def legacy_and_parallel(out, sg):
    """The same grid as legacy .vtk (ASCII and binary, file versions 4.2 and
    5.1, VTK 9's default) into ../vtk/, and as a .pvts of three pieces
    (vtkXMLPStructuredGridWriter's split, pieces sharing their interface
    nodes; appended base64 with zlib, the writer's defaults) into ../pvts/."""
    legacy = os.path.join(out, "..", "vtk")
    os.makedirs(legacy, exist_ok=True)
    # T as a FIELD array (how VTK writes a point array that is not the
    # active scalars), and as SCALARS with a LOOKUP_TABLE.
    active = vtk.vtkStructuredGrid()
    active.DeepCopy(sg)
    active.GetPointData().SetScalars(active.GetPointData().GetArray("T"))
    for version, kind, grid_, suffix in [
        ("42", "ascii", sg, ""), ("42", "binary", sg, ""), ("51", "ascii", sg, ""),
        ("51", "binary", sg, ""), ("42", "ascii", active, "_scalars"), ("51", "binary", active, "_scalars"),
    ]:
        if True:
            w = vtk.vtkStructuredGridWriter()
            w.SetFileName(os.path.join(legacy, f"{kind}_{version}{suffix}.vtk"))
            w.SetInputData(grid_)
            if version == "42":
                w.SetFileVersion(42)
            if kind == "binary":
                w.SetFileTypeToBinary()
            else:
                w.SetFileTypeToASCII()
            assert w.Write() == 1
    par = os.path.join(out, "..", "pvts")
    os.makedirs(par, exist_ok=True)
    w = vtk.vtkXMLPStructuredGridWriter()
    w.SetFileName(os.path.join(par, "pieces.pvts"))
    # Through VTK's own .vts reader, which reads the sub-extent the writer
    # asks for: one per piece (a data object given with SetInputData is
    # written whole in every piece).
    reader = vtk.vtkXMLStructuredGridReader()
    reader.SetFileName(os.path.join(out, "ascii_none_u64_le.vts"))
    w.SetInputConnection(reader.GetOutputPort())
    w.SetNumberOfPieces(3)
    w.SetStartPiece(0)
    w.SetEndPiece(2)
    assert w.Write() == 1


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(
        os.path.dirname(__file__), "..", "tests", "data", "vts")
    os.makedirs(out, exist_ok=True)
    f64, f32 = grid(False), grid(True)
    files = []
    # ASCII: codec, header and byte order do not apply.
    files.append(("ascii_none_u64_le.vts", f64, "ascii", "none", "u64", "le"))
    # Every binary mode with every codec, VTK's defaults otherwise (UInt64
    # headers, little-endian).
    for mode in ["binary", "raw", "b64"]:
        for codec in ["none", "zlib", "lz4", "lzma"]:
            files.append((f"{mode}_{codec}_u64_le.vts", f64, mode, codec, "u64", "le"))
    # Big-endian: every compressed mode (header words and values), and raw
    # uncompressed.
    for mode in ["binary", "raw", "b64"]:
        for codec in ["zlib", "lz4", "lzma"]:
            files.append((f"{mode}_{codec}_u64_be.vts", f64, mode, codec, "u64", "be"))
    files.append(("raw_none_u64_be.vts", f64, "raw", "none", "u64", "be"))
    # UInt32 headers (VTK's older default): each mode and each codec once.
    for mode, codec in [("binary", "none"), ("raw", "zlib"), ("raw", "lz4"), ("b64", "lzma"), ("b64", "none")]:
        files.append((f"{mode}_{codec}_u32_le.vts", f64, mode, codec, "u32", "le"))
    # Float32 points and scalars.
    files.append(("ascii_none_u64_le_f32.vts", f32, "ascii", "none", "u64", "le"))
    for mode in ["binary", "raw", "b64"]:
        files.append((f"{mode}_zlib_u32_be_f32.vts", f32, mode, "zlib", "u32", "be"))
    for name, sg, mode, codec, header, order in files:
        write(out, name, sg, mode, codec, header, order)
    with open(os.path.join(out, "manifest.txt"), "w") as m:
        m.write(f"# written by scripts/write_vts_samples.py with VTK {vtk.vtkVersion.GetVTKVersion()}\n")
        for f in files:
            m.write(f[0] + "\n")
    legacy_and_parallel(out, f64)


if __name__ == "__main__":
    main()
