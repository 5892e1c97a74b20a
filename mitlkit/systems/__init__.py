"""Weighted transition systems, their products with TBAs, and emptiness search.

Modules: `wts` (WTSs and the `TransitionSystem` protocol), `product/` (the Büchi WTS T ⊗ A_1 ⊗ …
⊗ A_k), `emptiness/` (accepting-lasso search), `run` (the runs and results it returns)."""
