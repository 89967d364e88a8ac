"""Sweeps and multi-objective tuning over closed-loop runs (book Chapter 9): the parameter
space (space.py), where evaluations run (executor.py), sweeps (sweep.py), tables (table.py),
plots (plots.py) and pymoo campaigns (moo.py)."""
