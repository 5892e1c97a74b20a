"""CLI subcommands: each module has `add_parser(subparsers)` (which sets `run`) and `run(args) -> int`.

Modules: `parse`, `eval`, `compile`, `check`, `abstract`, `plan`, `simulate` (one per command) and
`options` (argument types and choices they share)."""
