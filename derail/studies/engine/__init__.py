"""What every study runs on: the sweep driver (``driver``), the executor, the store, the
limit searches, the points and runs, the option fields and the runners."""
