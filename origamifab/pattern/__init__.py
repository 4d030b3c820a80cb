"""Crease-pattern stage: the CreasePattern type and its FOLD / SVG / DXF readers and writers."""
