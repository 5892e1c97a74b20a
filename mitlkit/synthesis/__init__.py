"""The five-step multi-agent synthesis procedure (docs/synthesis.md): `planner.plan(scenario) -> Plan`.

Modules:
- planner: `plan`, Step 1 and the choice of mode ("auto": horizon, then lasso);
- planning: `Planning`, one call of `plan` as it runs (the steps reported, how it ends);
- driver: `drive`, Steps 2–4 in order for any `Mode`;
- horizon_steps and lasso_steps: the two modes (`HorizonMode`, `LassoMode`), one function per step;
- automata (Step 1's A_i), individual (Step 2's explored T_i ⊗ A_i), horizon (horizon-indexed
  WTSs, R_i(k)), cover (the time-invariant reachable cover R_i);
- consistency (Def. consistent_runs), lasso (Steps 3/3b for lassos);
- joint_moves, joint and lasso_joint (Step 4's pruned joint searches), lasso_direct (lasso mode's
  Step 4 before Step 2, directly over T_p), team (separation and the team formula in the joint search),
  team_group (Step 3b with a team formula about some agents);
- result (the plan values: `Plan`, `Loop`, `AgentPlan`, `StepReport`, each with its `to_json`),
  plan_json (`read_plan`, plan.json's one reader), plan_summary (the human summary), export (--to).
"""
