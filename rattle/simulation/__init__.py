"""Simulation pipelines: a model integrated by a solver, with the bookkeeping a study needs.

``baseline`` (the baseline with a stiff SciPy solver, driving-gear motion), ``full`` (the coupled model
with located contact switches), ``decoupled`` (baseline first, then each pair's rattle SDOF) and
``four_dof`` (the thesis's Fig 2.11 model both ways).
"""
