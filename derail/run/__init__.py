"""One run: the scenario, the assembled model and its statics, the simulation and its result
file."""
