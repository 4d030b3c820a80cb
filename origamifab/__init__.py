"""origamifab: fold a polyhedral mesh from one uncut sheet, then score it on a plotter or laser.

The pipeline (see DESIGN.md): load -> cut -> solve -> crease -> plan -> encode -> send.
Each stage is a function in its sub-package; this module re-exports the ones a library user
calls most.
"""

__version__ = "0.1.0"


def __getattr__(name: str):
    """Lazy re-exports, so `import origamifab` stays fast (numpy and friends load on first use)."""
    if name == "load":
        from .mesh.load import load_mesh

        return load_mesh
    raise AttributeError(f"module 'origamifab' has no attribute {name!r}")
