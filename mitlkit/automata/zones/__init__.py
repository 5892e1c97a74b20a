"""Dense-time zones: Büchi emptiness of a network of components in dense time (docs/satisfiability.md).

Modules: `dbm` (difference-bound matrices: canonical forms, delay, reset, guards, inclusion, LU
extrapolation, rational points), `graph` (the zone graph of a network, built on the fly, with the
tick for time divergence), `witness` (lasso timed words with rational timestamps from its
accepting lassos), `retired` (the zones of states no accepting run starts from, for
inclusion-based pruning), `sat` (`check_sat`, `sat`, `valid`, `implies`: the search and the re-check by
the reference semantics).
"""
