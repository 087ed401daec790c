"""The limit curve over a Latin-hypercube sample of the vehicle's uncertain values: the
samples, the options, the study, its band (percentiles, modes, fragility, influence) and
file."""
