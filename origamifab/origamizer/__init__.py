"""Origamizer stage: molecules, conditions, the theta/w mapping, edge splitting, tuck proxy, creases, folded form."""
