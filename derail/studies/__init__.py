"""Studies over many runs: limit curves, record limits and safety diagrams, sensitivity,
mounting sweeps, the paper's studies, natural modes; their store, executor and provenance."""
