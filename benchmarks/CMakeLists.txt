# Google Benchmark and OMPL Benchmark programs arrive with the planner and benchmark issues.
