"""MITL: formulas, parser, printer, normal forms, timed words and the reference semantics.

Modules: `ast` (formulas as interned values), `numbers` (exact rationals as text), `limits` (size
limits), `parser`, `printer`, `serialize` (JSON trees), `normal` (NNF and simplification),
`words` (timed and lasso words), `semantics` (the reference semantics)."""
