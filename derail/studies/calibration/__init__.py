"""History matching of the vehicle's uncertain values against named targets: the study, its
runs, its file and the emulators."""
