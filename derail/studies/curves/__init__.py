"""The derailment-limit curve against the artificial wave's frequency (options, file,
study), the sensitivity of a limit to the vehicle's values, the containment limits."""
