"""The five-step multi-agent synthesis procedure (docs/synthesis.md): `planner.plan(scenario) -> Plan`.

Modules: planner (the five steps, `plan`), automata (Step 1), individual (Step 2's explored
T_i ⊗ A_i), horizon (horizon-indexed WTSs) and horizon_steps (the horizon procedure, Steps 2-4),
cover, lasso and lasso_steps (lasso plans over the time-invariant T_p), consistency (Def.
consistent_runs), joint_moves, joint and lasso_joint (Step 4's pruned searches), lasso_direct
(lasso mode's Step 4 before Step 2, directly over T_p), team
(separation and the team formula in the joint search), result (Plan, JSON, summary), export
(--to).
"""
