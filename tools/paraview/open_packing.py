"""ParaView macro: open one packing's time series with its force chains as tubes and its grains as
disks (docs/running.md, "Looking at a packing: ParaView"; the files: yade/FORMAT.md).

    pvpython tools/paraview/open_packing.py results/default/case2/vtk/1.pvd
    paraview --script=tools/paraview/open_packing.py      # then it asks for nothing: set PACKING=<.pvd>

or in ParaView's GUI: Macros → Import new macro… → this file, then click it with the .pvd path in
the environment variable PACKING (else it opens results/default/case2/vtk/1.pvd under the current
directory). A snapshot series (<seed>_footing.pvd) opens the same way and plays as a movie.

What it builds, the same pipeline that tests/test_vtk.py builds with VTK's own classes on a real
run's files (the test reads the numbers below from this file):
- the reader of the .pvd (a .vtm per time: blocks grains, contacts, boundaries);
- contacts: ExtractBlock, then Tube with the radius varied by the point scalars forceN (YADE's
  name: |normal force|, N/m), from TUBE_RADIUS_FRACTION × the middle of the grains' radius range at the weakest
  contact of the file to TUBE_RADIUS_FACTOR times that at the strongest, linear in between;
- grains: ExtractBlock, then Glyph, a sphere (ParaView's has radius 0.5) scaled by the point array
  radius × GLYPH_SCALE_FACTOR, so each glyph has its grain's radius; every point, no orientation;
  coloured by sigma's zz component (σ_zz, Pa) where the file has it (recorded states), else by
  linVelLen (|v|, snapshots);
- the boundaries as a wireframe; the camera looks along +y at the x–z plane.
Nothing here is imported outside ParaView: the paraview module is imported in main() only.
"""

import os
import sys

TUBE_SIDES = 12
TUBE_RADIUS_FRACTION = 0.1  # the thinnest tube's radius over the middle of the grains' radius range
TUBE_RADIUS_FACTOR = 5.0  # the thickest tube's radius over the thinnest's (ParaView's RadiusFactor)
GLYPH_SOURCE_RADIUS = 0.5  # ParaView's sphere glyph (vtkSphereSource of radius 0.5)
GLYPH_SCALE_FACTOR = 1.0 / GLYPH_SOURCE_RADIUS  # × the radius array: each glyph its grain's radius
DEFAULT_PACKING = os.path.join("results", "default", "case2", "vtk", "1.pvd")


def packing_path(argv):
    if len(argv) > 1:
        return argv[1]
    return os.environ.get("PACKING", DEFAULT_PACKING)


def block(simple, source, name, index):
    """The block `name` of the reader's multiblock (ParaView ≥ 5.10 selects by path, older by the
    flat index: 0 the root, then grains 1, contacts 2, boundaries 3), left a multiblock of polydata:
    Merge Blocks would make an unstructured grid of it, which the Tube filter refuses."""
    extract = simple.ExtractBlock(registrationName=name, Input=source)
    if hasattr(extract, "Selectors"):
        extract.Selectors = [f"/Root/{name}"]
    else:
        extract.BlockIndices = [index]
    return extract


def main(argv):
    from paraview import simple

    path = os.path.abspath(packing_path(argv))
    if not os.path.exists(path):
        raise SystemExit(f"open_packing: no such file {path} (give a packing's .pvd, e.g. {DEFAULT_PACKING})")
    reader = simple.PVDReader(registrationName=os.path.basename(path), FileName=path)
    reader.UpdatePipeline()
    grains = block(simple, reader, "grains", 1)
    contacts = block(simple, reader, "contacts", 2)
    boundaries = block(simple, reader, "boundaries", 3)
    grains.UpdatePipeline()
    radius_range = grains.PointData["radius"].GetRange()
    mean_radius = 0.5 * (radius_range[0] + radius_range[1])

    tube = simple.Tube(registrationName="force chains", Input=contacts)
    tube.Scalars = ["POINTS", "forceN"]
    tube.VaryRadius = "By Scalar"
    tube.Radius = TUBE_RADIUS_FRACTION * mean_radius
    tube.RadiusFactor = TUBE_RADIUS_FACTOR
    tube.NumberofSides = TUBE_SIDES

    glyph = simple.Glyph(registrationName="grains (disks)", Input=grains, GlyphType="Sphere")
    glyph.OrientationArray = ["POINTS", "No orientation array"]
    glyph.ScaleArray = ["POINTS", "radius"]
    glyph.ScaleFactor = GLYPH_SCALE_FACTOR
    glyph.GlyphMode = "All Points"
    glyph.GlyphType.Radius = GLYPH_SOURCE_RADIUS

    view = simple.GetActiveViewOrCreate("RenderView")
    shown = simple.Show(glyph, view)
    if "sigma" in grains.PointData.keys():
        simple.ColorBy(shown, ("POINTS", "sigma", "8"))  # component 8 of the row-major 3×3: zz
    else:
        simple.ColorBy(shown, ("POINTS", "linVelLen"))
    shown.SetScalarBarVisibility(view, True)
    chains = simple.Show(tube, view)
    simple.ColorBy(chains, ("POINTS", "forceN"))
    chains.SetScalarBarVisibility(view, True)
    walls = simple.Show(boundaries, view)
    walls.SetRepresentationType("Wireframe")
    view.CameraPosition = [0.0, -1.0, 0.0]
    view.CameraFocalPoint = [0.0, 0.0, 0.0]
    view.CameraViewUp = [0.0, 0.0, 1.0]
    view.ResetCamera()
    simple.Render(view)
    return reader, tube, glyph


if __name__ == "__main__" or "paraview.simple" in sys.modules:  # pvpython, or a macro inside ParaView
    main(sys.argv)
