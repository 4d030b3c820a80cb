"""Mesh stage: loading and validation (PolyMesh), topology, and cutting to a disk."""
