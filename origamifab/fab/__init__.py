"""Fabrication planning: machine profiles, sides, perforation, registration, ordering -> Job."""
