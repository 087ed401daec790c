"""The track: rail parameters and guard, earthquake and artificial excitation, irregularity,
viaduct structure."""
