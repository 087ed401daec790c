"""The critical scale of an earthquake record (options, file, study) and the running-safety
diagram over the period of the deck the track stands on."""
