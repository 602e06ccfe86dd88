#!/usr/bin/python3
"""Opens a pinhole mesh (PLY or STL) with VTK's own readers and prints, as JSON,
what a ParaView user would see: points, triangles, open/non-manifold edges,
and the enclosed volume and area by vtkMassProperties."""
import json
import sys

import vtk


def main(path):
    reader = vtk.vtkPLYReader() if path.lower().endswith(".ply") else vtk.vtkSTLReader()
    reader.SetFileName(path)
    if isinstance(reader, vtk.vtkSTLReader):
        reader.MergingOff()  # count the file's facets; welding comes below
    reader.Update()
    mesh = reader.GetOutput()
    triangles = mesh.GetNumberOfCells()
    # Volume and area from the triangles as read (welding changes neither).
    mass = vtk.vtkMassProperties()
    mass.SetInputData(mesh)
    mass.Update()
    if path.lower().endswith(".stl"):
        # STL has no shared vertices: weld by position, as any viewer does
        # (triangles with a vertex on a grid corner collapse then).
        clean = vtk.vtkCleanPolyData()
        clean.SetInputData(mesh)
        clean.PointMergingOn()
        clean.SetTolerance(0.0)
        clean.Update()
        mesh = clean.GetOutput()
    edges = vtk.vtkFeatureEdges()
    edges.SetInputData(mesh)
    edges.BoundaryEdgesOn()
    edges.NonManifoldEdgesOn()
    edges.FeatureEdgesOff()
    edges.ManifoldEdgesOff()
    edges.Update()
    print(json.dumps({
        "points": mesh.GetNumberOfPoints(),
        "triangles": triangles,  # as read, before any welding
        "open_or_nonmanifold_edges": edges.GetOutput().GetNumberOfCells(),
        "volume": mass.GetVolume(),
        "area": mass.GetSurfaceArea(),
    }))


if __name__ == "__main__":
    main(sys.argv[1])
