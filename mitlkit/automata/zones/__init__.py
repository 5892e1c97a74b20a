"""Dense-time zones: difference-bound matrices (`dbm`) and the zone graph of a network of components.

`dbm` holds the zone operations (numpy integer matrices, canonical forms, delay, reset, guards,
inclusion, LU extrapolation); docs/satisfiability.md says how the satisfiability check uses them.
"""
