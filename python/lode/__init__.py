"""Lode: keeps orebody wireframes up to date.

Meshes and polylines go in and out as numpy arrays: ``lode.Mesh(vertices, faces)`` with float64
(n, 3) positions and integer (m, 3) faces; polylines as lists of (k, 3) arrays, a closed loop
ending on its first point. Every call releases the GIL; ``threads=`` caps the TBB threads of one
call. See README.md ("Python") and docs/python.md.
"""

from ._lode import (
    __version__,
    CancelFlag,
    Cancelled,
    ConstraintError,
    Error,
    InvalidInput,
    IoError,
    Mesh,
    Model,
    ReadWarning,
    check,
    clip,
    model,
    read_mesh,
    read_points,
    read_polylines,
    reconstruct,
    repair,
    section,
    simplify,
    snap,
    update,
    write_mesh,
    write_polylines,
)

__all__ = [
    "CancelFlag", "Cancelled", "ConstraintError", "Error", "InvalidInput", "IoError", "Mesh", "Model",
    "ReadWarning", "check", "clip", "model", "read_mesh", "read_points", "read_polylines", "reconstruct", "repair",
    "section", "simplify", "snap", "update", "write_mesh", "write_polylines",
]
