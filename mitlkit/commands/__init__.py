"""CLI subcommands: each module has `add_parser(subparsers)` (which sets `run`) and `run(args) -> int`.

Modules: `parse`, `eval`, `compile`, `check`, `sat`, `valid`, `implies`, `abstract`, `plan`, `simulate`
(one per command; `valid` and `implies` share `sat`'s options and report) and
`options` (argument types and choices they share)."""
