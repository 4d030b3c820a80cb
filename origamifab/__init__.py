"""origamifab: fold a polyhedral mesh from one uncut sheet, then score it on a plotter or laser.

The pipeline (see DESIGN.md): load -> cut -> solve -> crease -> plan -> encode -> send.
Each stage is a function in its sub-package; this module re-exports the ones a library user
calls most.
"""

__version__ = "0.1.0"
