"""The vehicle's own analyses: its natural modes (and their names) on the linearised model,
and the mounting sweep of a single wheelset under preset loads."""
