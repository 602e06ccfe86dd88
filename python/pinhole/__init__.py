"""pinhole: the marching-cubes measurer of confocal z-stacks, on NumPy arrays.

    import pinhole
    stack = pinhole.read_stack("bead.ome.tif")
    m = pinhole.measure(stack.channel(0), voxel_um=stack.voxel_um, z_um=stack.z_um(0))
    for o in m.objects:
        print(o.id, o.volume_um3, o.area_um2, o.sphericity)

measure() gives the numbers `pinhole measure STACK.tif` prints for the same
settings, to the last bit; StreamingMeasurer takes the slices one at a time
as an acquisition delivers them; read_stack() is pinhole's own TIFF reader.
"""

from ._pinhole import (  # noqa: F401
    Measurement,
    Mesh,
    Object,
    Stack,
    StackError,
    StreamingMeasurer,
    __version__,
    keep_freed_heap_for_reuse,
    measure,
    read_stack,
)

__all__ = [
    "Measurement",
    "Mesh",
    "Object",
    "Stack",
    "StackError",
    "StreamingMeasurer",
    "keep_freed_heap_for_reuse",
    "measure",
    "read_stack",
]
