"""origamifab: fold a polyhedral mesh from one uncut sheet, then score it on a plotter or laser.

The pipeline (see DESIGN.md): load -> cut -> solve -> crease -> plan -> encode -> send.
Each stage is a function in its sub-package; this module re-exports the ones a library user
calls most.
"""

__version__ = "0.1.0"


# name -> (module, attribute) of the library API re-exported lazily
_LAZY = {
    "cut": (".mesh.cut", "cut"),
    "solve": (".origamizer.solve", "solve"),
    "crease": (".origamizer.crease", "crease"),
    "write_fold": (".pattern.fold", "write_fold"),
    "write": (".pattern.writers", "write_pattern"),
    "design": (".origamizer.design", "design"),
}


def __getattr__(name: str):
    """Lazy re-exports, so `import origamifab` stays fast (numpy and friends load on first use)."""
    if name == "load":
        from .mesh.load import load_mesh

        return load_mesh
    if name in _LAZY:
        import importlib

        module, attr = _LAZY[name]
        return getattr(importlib.import_module(module, __name__), attr)
    raise AttributeError(f"module 'origamifab' has no attribute {name!r}")
