"""Test support shared by tests and benchmarks: seeded generators (`generate`) and hypothesis strategies
(`strategies`) for formulas and lasso words. Not part of the installed package."""
