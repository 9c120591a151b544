#!/usr/bin/python3
"""Opens the .vtp files vtk_test wrote in VTK's own reader (vtkXMLPolyDataReader, Debian's
python3-vtk9) and checks what it finds: points, polygons or lines, and the update's
'displacement' point-data array. Exit 77 (ctest: skipped, never passed) when VTK is missing.

usage: vtk_check.py DIR"""
import os
import sys

try:
    import vtk  # noqa: F401
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
except ImportError:
    print("vtk_check: SKIPPED: python3-vtk9 is not installed")
    sys.exit(77)


def read(path):
    r = vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    if r.GetErrorCode() != 0:
        print("vtk_check: FAIL: VTK could not read " + path)
        sys.exit(1)
    return r.GetOutput()


def main():
    d = sys.argv[1]
    for name in ("mesh.vtp", "mesh_base64.vtp", "update.vtp"):
        out = read(os.path.join(d, name))
        if out.GetNumberOfPoints() == 0 or out.GetNumberOfPolys() == 0:
            print("vtk_check: FAIL: %s: %d points, %d polygons" % (name, out.GetNumberOfPoints(), out.GetNumberOfPolys()))
            sys.exit(1)
    a, b = read(os.path.join(d, "mesh.vtp")), read(os.path.join(d, "mesh_base64.vtp"))
    if a.GetNumberOfPoints() != b.GetNumberOfPoints() or a.GetPoint(7) != b.GetPoint(7):
        print("vtk_check: FAIL: raw and base64 files differ in VTK")
        sys.exit(1)
    u = read(os.path.join(d, "update.vtp"))
    disp = u.GetPointData().GetArray("displacement")
    if disp is None or disp.GetNumberOfTuples() != u.GetNumberOfPoints():
        print("vtk_check: FAIL: update.vtp has no displacement array per point")
        sys.exit(1)
    lines = read(os.path.join(d, "lines.vtp"))
    if lines.GetNumberOfLines() != 2:
        print("vtk_check: FAIL: lines.vtp: %d lines" % lines.GetNumberOfLines())
        sys.exit(1)
    print("vtk_check: OK")


if __name__ == "__main__":
    main()
