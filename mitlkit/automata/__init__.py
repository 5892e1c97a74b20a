"""Timed Büchi automata: the model, the MITL compiler and lasso-word acceptance.

Modules: `tba` (the `TimedBuchiAutomaton` value), `compile/` (MITL → one TBA, docs/compiler.md),
`components` (the per-operator components), `network` (MITL → a network of components),
`acceptance` and `network_acceptance` (exact acceptance of lasso words by a TBA / a network),
`zones/` (difference-bound matrices and zone graphs)."""
