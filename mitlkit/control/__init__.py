"""Feedback controllers from plans, closed-loop simulation, checks and plots.

Modules: `runs` (the discrete plan being lifted), `feedback` (the paper's feedback laws),
`targets` (the laws' end points fitted to the input bounds),
`simulate` (closed-loop simulation and its checks), `clearance` (the team checks: separation,
obstacle clearance, the team formula), `report` (what a simulation found), `plot` (figures,
headless)."""
